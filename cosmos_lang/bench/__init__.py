"""`cosmos bench`: how fast the controller runs, as ratios to a bare MuJoCo step."""

ROW_GROUPS = ("controller", "latency")  # the controller's speed (suite.py); what a user waits for (latency_rows.py)
