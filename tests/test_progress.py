"""covder.progress: log lines per step, and a bar only on an interactive terminal."""

from __future__ import annotations

import io
import logging

import pytest

from covder.core import progress


class _Tty(io.StringIO):
    def isatty(self) -> bool:
        return True


@pytest.fixture(autouse=True)
def _bars_off():
    yield
    progress.enable_bars(False)


def test_track_logs_each_step_and_the_end(caplog):
    with caplog.at_level(logging.INFO, logger="covder.core.progress"):
        out = list(progress.track([3, 4, 5], "levels", info=lambda L: f"level {L}"))
    assert out == [3, 4, 5]
    msgs = [r.getMessage() for r in caplog.records]
    assert msgs[:3] == ["levels: 1/3 (level 3)", "levels: 2/3 (level 4)", "levels: 3/3 (level 5)"]
    assert msgs[3].startswith("levels: done in ")


def test_bar_only_when_enabled_and_on_a_terminal(monkeypatch):
    tty = _Tty()
    monkeypatch.setattr("sys.stderr", tty)
    list(progress.track(range(4), "quiet", total=4))
    assert tty.getvalue() == ""  # off by default: library use stays quiet
    progress.enable_bars(True)
    list(progress.track(range(4), "loud", total=4))
    assert "loud [" in tty.getvalue() and "100.0%" in tty.getvalue()
    pipe = io.StringIO()  # not a terminal (a log file, a pipe): no bar
    monkeypatch.setattr("sys.stderr", pipe)
    list(progress.track(range(4), "piped", total=4))
    assert pipe.getvalue() == ""


def test_log_to_routes_progress_to_the_rule_log(tmp_path, monkeypatch):
    import sys

    from covder.tools.provenance import log_to

    root = logging.getLogger()
    monkeypatch.setattr(root, "handlers", list(root.handlers))  # restored afterwards
    monkeypatch.setattr(root, "level", root.level)
    monkeypatch.setattr(sys, "excepthook", sys.excepthook)
    path = tmp_path / "rule.log"
    log_to(path)
    list(progress.track(["a"], "fields", info=str))
    for h in root.handlers:
        h.flush()
    text = path.read_text()
    assert "covder.core.progress: fields: 1/1 (a)" in text


def test_the_bar_shows_the_first_40_characters_of_the_note(monkeypatch):
    tty = _Tty()
    monkeypatch.setattr("sys.stderr", tty)
    progress.enable_bars(True)
    bar = progress.Bar("x", total=4, width=4)
    bar.draw(1, note="n" * 39 + "ABC", force=True)
    line = tty.getvalue()
    assert "[#...]" in line and " 25.0% " in line
    assert line.endswith("n" * 39 + "A")


def test_track_takes_a_generator_and_a_lazy_iterable_with_its_total(caplog):
    with caplog.at_level(logging.INFO, logger="covder.core.progress"):
        assert list(progress.track((L for L in (1, 2)), "gen")) == [1, 2]
    assert [r.getMessage() for r in caplog.records][:2] == ["gen: 1/2", "gen: 2/2"]
    import itertools

    seen = []
    for x in progress.track(itertools.count(), "lazy", total=3):  # never listed
        seen.append(x)
        if x == 2:
            break
    assert seen == [0, 1, 2]


def test_the_bar_is_full_at_most_and_full_for_an_empty_loop(monkeypatch):
    tty = _Tty()
    monkeypatch.setattr("sys.stderr", tty)
    progress.enable_bars(True)
    bar = progress.Bar("x", total=4, width=4)
    bar.draw(10, force=True)  # past the total: full, 100 %
    assert "[####] 100.0% " in tty.getvalue()
    bar.draw(-1, force=True)  # before the start: empty
    assert "[....]   0.0% " in tty.getvalue()
    empty = progress.Bar("none", total=0, width=4)
    empty.draw(0, force=True)
    assert "none [####] 100.0% " in tty.getvalue()


# --------------------------------------------------------------------------- seed-1 survivors
class _Clock:
    def __init__(self, *values):
        self.values = list(values)

    def perf_counter(self):
        return self.values.pop(0)


def test_the_bar_redraws_at_most_every_fifth_of_a_second_by_default(monkeypatch):
    tty = _Tty()
    monkeypatch.setattr("sys.stderr", tty)
    progress.enable_bars(True)
    monkeypatch.setattr(progress, "time", _Clock(10.0, 10.1, 10.19, 10.3, 10.4))
    bar = progress.Bar("x", total=4)  # made at t = 10
    bar.draw(1)  # 0.1 s later: not yet
    bar.draw(2)  # 0.19 s: not yet
    assert tty.getvalue() == ""
    bar.draw(3)  # 0.3 s: drawn, 28 cells wide
    assert tty.getvalue() == "\rx [#####################.......]  75.0%    0.3 s " + " " * 40
    bar.draw(4)  # 0.1 s after that redraw: not yet
    assert tty.getvalue().count("\r") == 1


def test_track_draws_the_work_done_before_each_item_and_logs_the_loop_time(monkeypatch,
                                                                           caplog):
    tty = _Tty()
    monkeypatch.setattr("sys.stderr", tty)
    progress.enable_bars(True)
    # the bar's start, the loop's start, its three draws, its end, the closing draw
    # (the draws come faster than every 0.2 s: each item's draw is forced)
    monkeypatch.setattr(progress, "time", _Clock(0.0, 100.0, 0.01, 0.02, 0.03, 102.5, 0.04))
    with caplog.at_level(logging.INFO, logger="covder.core.progress"):
        assert list(progress.track("abc", "letters")) == ["a", "b", "c"]
    draws = tty.getvalue().split("\r")[1:]
    assert [d.split("] ")[1].split("%")[0].strip() for d in draws] == ["0.0", "33.3", "66.7",
                                                                       "100.0"]
    assert caplog.records[-1].getMessage() == "letters: done in 2.50 s"
