"""`cosmos repl`: an interactive session on a persistent simulated arm (state, monitor commands, input, loop)."""
