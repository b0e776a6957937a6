"""covder.core.resources tested directly, with a scripted clock and memory readings (the
benchmarks' own tests in test_bench.py measure real calls)."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

from covder.core import resources


class _Clock:
    """perf_counter() returning scripted times: call k starts at t0[k] and lasts dur[k]."""

    def __init__(self, durations):
        self.values = []
        t = 100.0
        for d in durations:
            self.values += [t, t + d]
            t += d + 1.0
        self.values.reverse()

    def perf_counter(self):
        return self.values.pop()


def _quiet_memory(monkeypatch, peak_kib=2048, base_kib=1024, child_kib=0, reset=True):
    monkeypatch.setattr(resources, "_reset_peak", lambda: reset)
    monkeypatch.setattr(resources, "_proc_status_kib", lambda field: base_kib)
    monkeypatch.setattr(resources, "_self_peak_kib", lambda: peak_kib)
    monkeypatch.setattr(resources.resource, "getrusage",
                        lambda who: SimpleNamespace(ru_maxrss=child_kib))


@pytest.mark.parametrize("durations, runs, best", [
    ([0.5, 0.3, 0.4], 3, 0.3),        # fast: best of REPEATS
    ([0.999, 2.0, 0.7], 3, 0.7),      # just under FAST_S: still repeated
    ([1.0], 1, 1.0),                  # at FAST_S: one run
    ([3.0], 1, 3.0),
])
def test_measure_repeats_only_fast_calls_and_keeps_the_best(monkeypatch, durations, runs,
                                                             best):
    monkeypatch.setattr(resources, "time", _Clock(durations))
    _quiet_memory(monkeypatch)
    calls = []
    m = resources.measure(lambda: calls.append(1) or len(calls), keep=True)
    assert (m.runs, len(calls), m.result) == (runs, runs, runs)
    assert m.seconds == pytest.approx(best, abs=1e-12)


def test_measure_runs_once_without_repeat_and_drops_the_result_unless_kept(monkeypatch):
    monkeypatch.setattr(resources, "time", _Clock([0.01, 0.01, 0.01]))
    _quiet_memory(monkeypatch)
    m = resources.measure(lambda: "big", repeat=False)
    assert (m.runs, m.result) == (1, None)
    assert m.seconds == pytest.approx(0.01)


def test_measure_peak_and_children_in_mib_above_the_base(monkeypatch):
    monkeypatch.setattr(resources, "time", _Clock([2.0]))
    _quiet_memory(monkeypatch, peak_kib=1024 + 3 * 1024, base_kib=1024,
                  child_kib=1024 + 512)
    m = resources.measure(lambda: None)
    assert (m.peak_mb, m.children_peak_mb) == (3.0, 0.5)
    # below the base: never negative; no child process: exactly 0
    monkeypatch.setattr(resources, "time", _Clock([2.0]))
    _quiet_memory(monkeypatch, peak_kib=512, base_kib=1024, child_kib=0)
    m = resources.measure(lambda: None)
    assert (m.peak_mb, m.children_peak_mb) == (0.0, 0.0)
    monkeypatch.setattr(resources, "time", _Clock([2.0]))
    _quiet_memory(monkeypatch, peak_kib=2048, base_kib=1024, child_kib=100)
    assert resources.measure(lambda: None).children_peak_mb == 0.0


def test_measure_without_a_peak_reset_takes_the_current_peak_as_base(monkeypatch):
    monkeypatch.setattr(resources, "time", _Clock([2.0]))
    peaks = iter([5000, 5000 + 2048])  # the setup's peak, then the task's
    monkeypatch.setattr(resources, "_reset_peak", lambda: False)
    monkeypatch.setattr(resources, "_proc_status_kib", lambda field: 1)  # not read
    monkeypatch.setattr(resources, "_self_peak_kib", lambda: next(peaks))
    monkeypatch.setattr(resources.resource, "getrusage",
                        lambda who: SimpleNamespace(ru_maxrss=0))
    assert resources.measure(lambda: None).peak_mb == 2.0


def test_measure_with_no_vmrss_line_takes_a_zero_base(monkeypatch):
    monkeypatch.setattr(resources, "time", _Clock([2.0]))
    _quiet_memory(monkeypatch, peak_kib=1024, base_kib=None)
    assert resources.measure(lambda: None).peak_mb == 1.0


def test_proc_status_reads_the_named_field_in_kib(monkeypatch, tmp_path):
    import builtins

    status = tmp_path / "status"
    status.write_text("Name:\tpython\nVmHWMx:\t7 kB\nVmHWM:\t  123456 kB\nVmRSS:\t99 kB\n")
    real_open = builtins.open
    monkeypatch.setattr(builtins, "open",
                        lambda path, *a, **k: real_open(status if path == "/proc/self/status"
                                                        else path, *a, **k))
    assert resources._proc_status_kib("VmHWM") == 123456
    assert resources._proc_status_kib("VmRSS") == 99
    assert resources._proc_status_kib("VmSwap") is None
    assert resources._self_peak_kib() == 123456


def test_self_peak_falls_back_to_getrusage(monkeypatch):
    monkeypatch.setattr(resources, "_proc_status_kib", lambda field: None)
    monkeypatch.setattr(resources.resource, "getrusage",
                        lambda who: SimpleNamespace(ru_maxrss=4321 if who ==
                                                    resources.resource.RUSAGE_SELF else -1))
    assert resources._self_peak_kib() == 4321


def test_reset_peak_writes_5_to_clear_refs_or_says_it_cannot(monkeypatch, tmp_path):
    import builtins

    target = tmp_path / "clear_refs"
    real_open = builtins.open

    def fake_open(path, *a, **k):
        if path == "/proc/self/clear_refs":
            return real_open(target, *a, **k)
        return real_open(path, *a, **k)

    monkeypatch.setattr(builtins, "open", fake_open)
    assert resources._reset_peak() is True
    assert target.read_text() == "5"

    def no_proc(path, *a, **k):
        raise PermissionError("read-only /proc")

    monkeypatch.setattr(builtins, "open", no_proc)
    assert resources._reset_peak() is False


def test_return_free_heap_calls_glibc_malloc_trim(monkeypatch):
    calls = []
    monkeypatch.setattr(resources.ctypes, "CDLL", lambda name: SimpleNamespace(
        malloc_trim=lambda pad: calls.append(name)))
    resources.return_free_heap()
    assert calls == ["libc.so.6"]  # the pad (0 or a few bytes) rounds to a page either way

    def missing(name):
        raise OSError("no glibc")

    monkeypatch.setattr(resources.ctypes, "CDLL", missing)
    resources.return_free_heap()  # nothing to trim elsewhere: no error
