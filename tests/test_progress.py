"""The progress line: only on a terminal, redrawn in place, its clock going between calls."""
import io
import re
import time

from rik.progress import Progress


class Terminal(io.StringIO):
    def isatty(self):
        return True


def lines(stream):
    """What each redraw showed: the text after each carriage return."""
    return [part.replace("\x1b[K", "") for part in stream.getvalue().split("\r") if part]


def test_nothing_is_drawn_on_a_stream_that_is_not_a_terminal():
    out = io.StringIO()
    with Progress("sweep", stream=out) as progress:
        progress(1, 4)
        time.sleep(0.05)
    assert out.getvalue() == ""


def test_the_clock_goes_on_between_two_calls_and_the_line_goes_at_the_end():
    out = Terminal()
    with Progress("sweep", stream=out, tick=0.05) as progress:
        progress(1, 4)
        time.sleep(0.4)  # one long step: the line is drawn again, with a later time
        shown = lines(out)
    assert all(re.fullmatch(r"sweep 1/4 \(\d+\.\d s\)", s) for s in shown)
    assert len(shown) >= 3 and shown[-1] != shown[0]
    assert out.getvalue().endswith("\r\x1b[K")  # closed: the line is wiped
    after = out.getvalue()
    time.sleep(0.15)
    assert out.getvalue() == after  # and the clock has stopped


def test_no_tick_before_the_first_call_nor_after_the_last_cell():
    out = Terminal()
    with Progress("solve", stream=out, tick=0.02) as progress:
        time.sleep(0.1)
        assert out.getvalue() == ""  # nothing to show yet
        progress(3, 3)
        drawn = out.getvalue()
        time.sleep(0.1)
        assert out.getvalue() == drawn  # finished: not drawn again


def test_a_line_cleared_for_a_message_comes_back_at_the_next_tick():
    out = Terminal()
    with Progress("sweep", stream=out, tick=0.05) as progress:
        progress(0, 2)
        progress.clear()
        assert out.getvalue().endswith("\r\x1b[K")
        time.sleep(0.3)
        assert re.search(r"sweep 0/2 \(\d+\.\d s\)$", out.getvalue().replace("\x1b[K", ""))


def test_the_last_cell_is_drawn_however_soon_after_the_one_before():
    from rik.progress import Progress

    out = Terminal()
    progress = Progress("sweep", stream=out, min_interval=60.0, tick=0)
    progress(1, 3)
    progress(2, 3)  # within min_interval: not drawn
    progress(3, 3)  # the last: drawn all the same
    shown = [p.replace("\x1b[K", "") for p in out.getvalue().split("\r") if p]
    assert [s.split(" (")[0] for s in shown] == ["sweep 1/3", "sweep 3/3"]


def test_a_line_already_cleared_is_not_cleared_again():
    from rik.progress import Progress

    out = Terminal()
    progress = Progress("sweep", stream=out, tick=0)
    progress(1, 2)
    progress.clear()
    cleared = out.getvalue()
    assert cleared.endswith("\r\x1b[K")
    progress.clear()
    progress.close()
    assert out.getvalue() == cleared
