"""What `cosmos run` shows while it runs: a live line on a terminal, one line per segment otherwise.

On a pipe or a file each segment's start is one line, flushed as it is printed, so whoever reads the
output (a log, `tee`, a test) sees the run under way. An output that goes away (`| head` closing, the
terminal closing) silences the display, never the run: its recording is still written.
"""

from __future__ import annotations

from rich.console import Console
from rich.live import Live
from rich.text import Text

from cosmos_lang.lang.plan import Plan, Segment

REFRESH_S = 0.1  # [s] of simulated time between updates of the live line


class Progress:
    """`tick(t, instruction, line)` every servo tick; `printed(text)` for the program's prints."""

    def __init__(self, plan: Plan, console: Console, quiet: bool = False):
        self.plan, self.console, self.quiet = plan, console, quiet
        self.segments = sum(isinstance(i, Segment) for i in plan.instructions)
        self.live = Live(console=console, transient=True, refresh_per_second=8) if console.is_terminal and not quiet else None
        self.instruction, self.next_update_s, self.started = -1, 0.0, 0
        self.gone = False

    def __enter__(self) -> Progress:
        if self.live is not None:
            self._guarded(self.live.__enter__)
        return self

    def __exit__(self, *exc) -> None:
        if self.live is not None:
            self._guarded(lambda: self.live.__exit__(*exc))

    def _guarded(self, show) -> None:
        """Show something; if the output is gone (OSError: a closed pipe, a hung-up terminal), go quiet."""
        if self.gone:
            return
        try:
            show()
        except OSError:
            self.gone = self.quiet = True
            if self.live is not None:
                try:
                    self.live.stop()
                except OSError:
                    pass
                self.live = None

    def _statement(self, pc: int) -> str:
        span = self.plan.instructions[pc].span
        return f"line {span.line}: {self.plan.statement_text(span)}"

    def tick(self, t_s: float, pc: int, line: int) -> None:
        if pc != self.instruction:
            self.instruction = pc
            if pc >= 0:
                self.started += 1
                if self.live is None and not self.quiet:
                    text = f"  {t_s:7.2f} s  {self._statement(pc)}"
                    self._guarded(lambda: self.console.print(text))
        if self.live is not None and t_s >= self.next_update_s:
            self.next_update_s = t_s + REFRESH_S
            where = self._statement(pc) if pc >= 0 else "holding the start configuration"
            text = Text(f"  simulated {t_s:6.2f} s  segment {self.started}  {where}")
            self._guarded(lambda: self.live.update(text))

    def printed(self, text: str) -> None:
        if not self.quiet:
            self._guarded(lambda: self.console.print(f"  print: {text}"))
