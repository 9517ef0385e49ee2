"""Meshcat visualisation of a plan, a live run and a recording (optional: needs the `meshcat` package).

Data flows one way into here: a plan (or a recording's meta["plan"], read back by `Plan.from_dict`) gives the scene,
recorded rows give its state; nothing here touches the plant.
"""
