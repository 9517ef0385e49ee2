"""`cosmos bench`: how fast the controller runs, as ratios to a bare MuJoCo step."""
