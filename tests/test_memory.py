"""The memory limit of MODEL §5 (:mod:`synth.files.memory`): a file that cannot fit is
refused before it is read, and memory that runs out later is an input too large (exit 2),
never a bug."""

import json
import resource

import pytest
from typer.testing import CliRunner

from synth.cli import app
from synth.errors import InputError
from synth.files.io import load_pgraph, load_problem, read_json
from synth.files.memory import (BYTES_PER_BYTE, LIMIT_VARIABLE, Room, memory_left, parse_size,
                                require_room)

MiB = 1 << 20


@pytest.mark.parametrize("text, size", [("0", 0), ("123", 123), ("4k", 4096), ("4KiB", 4096),
                                        ("2M", 2 * MiB), ("1.5G", 3 << 29), ("1T", 1 << 40),
                                        (" 7 MB ", 7 * MiB)])
def test_sizes(text, size):
    assert parse_size(text) == size


@pytest.mark.parametrize("text", ["", "M", "-1", "1.2.3", "5X", "1e9"])
def test_bad_sizes(text):
    with pytest.raises(ValueError, match="not a size"):
        parse_size(text)


def fake_proc(tmp_path, available_kib=None, vmsize_kib=None):
    proc = tmp_path / "proc"
    (proc / "self").mkdir(parents=True)
    if available_kib is not None:
        (proc / "meminfo").write_text(f"MemTotal: 99999999 kB\nMemAvailable: {available_kib} kB\n")
    if vmsize_kib is not None:
        (proc / "self" / "status").write_text(f"Name: x\nVmSize:\t{vmsize_kib} kB\n")
    return proc


def test_the_least_limit_is_named(tmp_path, monkeypatch):
    monkeypatch.setattr(resource, "getrlimit", lambda _: (-1, -1))
    proc = fake_proc(tmp_path, available_kib=8 * 1024)
    cgroup = tmp_path / "cg"
    cgroup.mkdir()
    assert memory_left({}, proc=proc, cgroup=cgroup) == Room(8 * MiB, "the system's MemAvailable")
    (cgroup / "memory.max").write_text("max\n")
    (cgroup / "memory.current").write_text("100\n")
    assert memory_left({}, proc=proc, cgroup=cgroup).bytes == 8 * MiB
    (cgroup / "memory.max").write_text(f"{6 * MiB}\n")
    (cgroup / "memory.current").write_text(f"{MiB}\n")
    assert memory_left({}, proc=proc, cgroup=cgroup) == \
        Room(5 * MiB, "the control group's memory.max")
    room = memory_left({LIMIT_VARIABLE: "3M"}, proc=proc, cgroup=cgroup)
    assert room == Room(3 * MiB, f"{LIMIT_VARIABLE}=3M")
    assert memory_left({LIMIT_VARIABLE: "30M"}, proc=proc, cgroup=cgroup).bytes == 5 * MiB
    monkeypatch.setattr(resource, "getrlimit", lambda _: (4 * MiB, -1))
    fake = fake_proc(tmp_path / "b", available_kib=8 * 1024, vmsize_kib=1024)
    room = memory_left({}, proc=fake, cgroup=cgroup)
    assert room.bytes == 3 * MiB and "ulimit -v" in room.source and "4 MiB" in room.source
    empty = fake_proc(tmp_path / "c")
    monkeypatch.setattr(resource, "getrlimit", lambda _: (-1, -1))
    assert memory_left({}, proc=empty, cgroup=tmp_path / "none") is None


def test_a_bad_variable_names_itself():
    with pytest.raises(InputError) as err:
        memory_left({LIMIT_VARIABLE: "lots"})
    assert err.value.key == LIMIT_VARIABLE and err.value.value == "lots"


def test_require_room_at_the_edge():
    size = 10 * MiB
    require_room("w.json", size, Room(BYTES_PER_BYTE * size, "X"))     # just fits
    with pytest.raises(InputError) as err:
        require_room("w.json", size, Room(BYTES_PER_BYTE * size - 1, "X"))
    assert err.value.file == "w.json" and "X" in str(err.value) and "10 MiB" in str(err.value)
    with pytest.raises(InputError, match="0 bytes are left"):
        require_room("w.json", size, Room(-5, "X"))


def big_world(path, n=30_000):
    """A p-graph file (of over 1 MiB with the default ``n``)."""
    vertices = {f"v{i}": ("act" if i % 2 == 0 else "obs") for i in range(n)}
    edges = [[f"v{i}", f"v{i + 1}", "a" if i % 2 == 0 else "o"] for i in range(n - 1)]
    path.write_text(json.dumps({"vertices": vertices, "initial": ["v0"], "edges": edges}))
    return path


def test_files_that_cannot_fit_are_refused(tmp_path, monkeypatch):
    world = big_world(tmp_path / "world.json")
    assert world.stat().st_size >= MiB and len(load_pgraph(world).vertices) == 30_000
    monkeypatch.setenv(LIMIT_VARIABLE, "1M")
    for read in (load_pgraph, read_json):
        with pytest.raises(InputError, match="needs at least") as err:
            read(world)
        assert err.value.file == str(world) and f"{LIMIT_VARIABLE}=1M" in str(err.value)
    problem = tmp_path / "problem.json"
    problem.write_text(json.dumps({"world": "world.json", "goal": ["v29999"]}))
    with pytest.raises(InputError, match="needs at least") as err:
        load_problem(problem)
    assert err.value.file.endswith("world.json")
    small = tmp_path / "small.json"
    small.write_text(json.dumps({"vertices": {"s": "act"}, "initial": ["s"], "edges": []}))
    monkeypatch.setenv(LIMIT_VARIABLE, "1")
    assert len(load_pgraph(small).vertices) == 1           # under 1 MiB: never refused


def run_cli(*args, env):
    return CliRunner().invoke(app, list(args), env=env)


def test_cli_refuses_with_the_limit_named(tmp_path):
    world = big_world(tmp_path / "world.json")
    r = run_cli("sde", str(world), env={LIMIT_VARIABLE: "1M"})
    assert r.exit_code == 2 and "needs at least" in r.stderr and "Traceback" not in r.stderr
    assert str(world) in r.stderr and f"{LIMIT_VARIABLE}=1M" in r.stderr
    r = run_cli("sde", str(world), env={LIMIT_VARIABLE: "much"})
    assert r.exit_code == 2 and LIMIT_VARIABLE in r.stderr and "much" in r.stderr


def test_memory_running_out_later_is_an_input_too_large(tmp_path, monkeypatch):
    import synth.cli.analysis as analysis

    def exhausted(*args, **kwargs):
        raise MemoryError
    world = big_world(tmp_path / "world.json", n=10)
    monkeypatch.setattr(analysis.ops, "sde", exhausted)
    r = run_cli("sde", str(world), env={LIMIT_VARIABLE: "3G"})
    assert r.exit_code == 2, r.stderr
    assert "out of memory" in r.stderr and f"{LIMIT_VARIABLE}=3G" in r.stderr
    assert "internal error" not in r.stderr and "Traceback" not in r.stderr


def test_an_address_space_limit_of_zero_is_a_limit(tmp_path, monkeypatch):
    """``ulimit -v`` 0 is a limit of no bytes (RLIM_INFINITY is -1), not "no limit"."""
    monkeypatch.setattr(resource, "getrlimit", lambda _: (0, -1))
    room = memory_left({}, proc=fake_proc(tmp_path), cgroup=tmp_path / "none")
    assert room is not None and room.bytes == 0 and "ulimit -v" in room.source
