"""The one-line progress display (``app.progress``): drawn on a terminal only, throttled."""

import io

from bumper_mdp.app.progress import Progress


class Terminal(io.StringIO):
    def isatty(self):
        return True


def test_a_terminal_sees_the_count_redrawn_at_most_ten_times_a_second_and_the_last():
    out = Terminal()
    with Progress(1000, 'learning', out) as p:
        for _ in range(1000):
            p.step(note='x')
    text = out.getvalue()
    assert text.endswith('\rlearning: 1000/1000 x\x1b[K\n')  # the last one is always drawn
    assert 2 <= text.count('\r') < 50  # throttled: not one line per step


def test_a_pipe_or_a_file_gets_nothing():
    out = io.StringIO()
    with Progress(3, 'learning', out) as p:
        p.step(3)
    assert out.getvalue() == '' and p.done == 3
