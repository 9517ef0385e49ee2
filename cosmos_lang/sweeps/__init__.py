"""`cosmos sweep`: a program's success rate over many trials, each on its own draw of the plant (docs/sweeps.md).

trial.py (one trial and its row) -> stats.py (rates, failure modes, effects) -> store.py (the sweep's
folder) -> prepared.py (what a worker does once) -> local.py / ray_backend.py (where trials run) ->
runner.py (a sweep from start to end) -> report.py (summary.json, trials.csv, report.png).
"""
