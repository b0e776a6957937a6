"""covder.reduced.eigensolver.memory's reading of the memory available: MemAvailable
from /proc/meminfo (not the first line), capped by a cgroup v2 limit less its usage,
overridden by COVDER_MEMORY_BYTES."""

import io

import pytest

from covder.reduced.eigensolver import memory

MEMINFO = "MemTotal:       24000000 kB\nMemFree:         1000000 kB\nMemAvailable:    8000000 kB\n"


def _files(files):
    def fake_open(path, *args, **kwargs):
        if path in files:
            return io.StringIO(files[path])
        raise OSError(path)

    return fake_open


@pytest.mark.parametrize("cgroup, want", [
    (None, 1024.0 * 8000000),  # no cgroup files: MemAvailable
    (("max", "5"), 1024.0 * 8000000),  # an unlimited cgroup
    ((str(2 * 1024**3), str(1024**3)), float(1024**3)),  # the cgroup's limit less its use
])
def test_available_bytes_reads_memavailable_and_the_cgroup(monkeypatch, cgroup, want):
    monkeypatch.delenv("COVDER_MEMORY_BYTES", raising=False)
    files = {"/proc/meminfo": MEMINFO}
    if cgroup is not None:
        files["/sys/fs/cgroup/memory.max"], files["/sys/fs/cgroup/memory.current"] = cgroup
    monkeypatch.setattr(memory, "open", _files(files), raising=False)
    assert memory.available_bytes() == want
    monkeypatch.setenv("COVDER_MEMORY_BYTES", "12345")
    assert memory.available_bytes() == 12345.0


def test_nothing_readable_means_no_limit(monkeypatch):
    monkeypatch.delenv("COVDER_MEMORY_BYTES", raising=False)
    monkeypatch.setattr(memory, "open", _files({}), raising=False)
    assert memory.available_bytes() == float("inf")
