"""`cosmos validate`: the paper's claims as measured experiments on the simulated arm."""
