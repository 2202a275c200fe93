"""Bad input, tried systematically (issue 14, item 4): every shipped case file, key by
key, with a value of the wrong type, below its lower bound, above its upper bound, not
among its choices; an unknown key, an unknown section, malformed TOML; and the
inconsistent combinations (two free streams, a missing or corrupt mode file, the body
through the wing). Each must give one line naming the file and the key (and, through
the command line, exit status 2 with no traceback). The mutations come from the key
declarations of aerowarp/case.py (their types, bounds and choices), so a new key is
tried without editing this file."""
import dataclasses
import tomllib
from pathlib import Path

import pytest

import aerowarp.case as C
from aerowarp.cli import main

ROOT = Path(__file__).resolve().parents[1]
CASES = sorted((ROOT / "cases").rglob("*.toml"))


def dump(d, prefix=()) -> str:
    """TOML text of a parsed case (scalars, lists, nested tables)."""
    def val(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, str):
            return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
        if isinstance(v, list):
            return "[" + ", ".join(val(x) for x in v) + "]"
        return repr(v)
    lines = [f"{k} = {val(v)}" for k, v in d.items() if not isinstance(v, dict)]
    text = (f"[{'.'.join(prefix)}]\n" if prefix and lines else "") + "".join(
        line + "\n" for line in lines)
    for k, v in d.items():
        if isinstance(v, dict):
            text += dump(v, prefix + (k,))
    return text


def declared_keys(cls=C.Case, prefix=()):
    for f in dataclasses.fields(cls):
        if "section" in f.metadata:
            yield from declared_keys(f.metadata["section"], prefix + (f.name,))
        elif "doc" in f.metadata and not f.metadata.get("internal"):
            yield prefix, f


def wrong_values(f):
    """(what, value) pairs no case may accept for the key declared by field ``f``."""
    m, t = f.metadata, str(f.type)
    out = [("wrong type", "text" if ("float" in t or "int" in t) else
            (3.5 if "str" in t else "x"))]
    if m.get("low") is not None:
        out.append(("below its bound", m["low"] - 1.0))
    if m.get("high") is not None:
        out.append(("above its bound", m["high"] + 1.0))
    if m.get("choices"):
        out.append(("not a choice", "not_a_choice"))
    return out


def mutations():
    for path in CASES:
        base = tomllib.loads(path.read_text())
        for prefix, f in declared_keys():
            node = base
            for p in prefix:
                node = node.get(p) if isinstance(node, dict) else None
            if not isinstance(node, dict):
                continue          # the section is not in this case (wing.left, body, ...)
            for what, value in wrong_values(f):
                d = tomllib.loads(path.read_text())
                n = d
                for p in prefix:
                    n = n[p]
                n[f.name] = value
                yield path, ".".join(prefix + (f.name,)), what, dump(d)
        text = path.read_text()
        yield path, "points_on_cord", "unknown key", text.replace("[grid]", "[grid]\npoints_on_cord = 20", 1)
        yield path, "gird", "unknown section", text + "\n[gird]\nx = 1\n"
        yield path, None, "malformed TOML", text + "\n[grid\n"


def test_every_wrong_value_of_every_shipped_case_is_one_line_naming_file_and_key(tmp_path):
    tried = 0
    for path, key, what, text in mutations():
        where = tmp_path / path.name
        with pytest.raises(C.CaseError) as err:
            C.parse_case(text, str(where))
        msg = str(err.value)
        assert "\n" not in msg, (path.name, key, what, msg)
        assert msg.startswith(str(where)), (path.name, key, what, msg)
        if key is not None:
            assert key.split(".")[-1] in msg, (path.name, key, what, msg)
        tried += 1
    # 20 shipped cases, every declared key they hold: about 3000 wrong files
    assert len(CASES) >= 20 and tried > 2500, tried


AGARD = ROOT / "cases" / "agard445_6" / "mach_0901.toml"
CYLINDER = ROOT / "cases" / "rectangular_wing_cylinder_pitch.toml"
MODES = str(ROOT / "aerowarp" / "data" / "agard445" / "445.6-mode.dat")


def _agard(tmp_path, old, new):
    text = AGARD.read_text().replace('"../../aerowarp/data/agard445/445.6-mode.dat"',
                                     repr(MODES).replace("'", '"'))
    assert old in text
    p = tmp_path / "case.toml"
    p.write_text(text.replace(old, new, 1))
    return p


@pytest.mark.parametrize("what, make, expect", [
    ("two free streams", lambda t: _agard(t, "speed_index = 0.37", "speed_index = 0.37\nvelocity = 500.0"),
     "flow.speed_index"),
    ("a missing mode file", lambda t: _agard(t, repr(MODES).replace("'", '"'), '"nowhere.dat"'),
     "structure.modes_file"),
    ("a corrupt mode file", lambda t: (t.joinpath("bad.dat").write_text("1 2 x\nnot modes\n"),
                                       _agard(t, repr(MODES).replace("'", '"'), '"bad.dat"'))[1],
     "structure.modes_file"),
    ("a mode file short of the tip (the wing 1.5 times longer than the file's)",
     lambda t: _agard(t, "semispan = 30.0", "semispan = 45.0"), "structure.modes_file"),
    ("the body through the wing", lambda t: t.joinpath("c.toml").write_text(
        CYLINDER.read_text().replace("radius = 0.25", "radius = 3.0")) and t / "c.toml",
     "wing.right.root_y"),
])
def test_inconsistent_cases_are_refused_by_the_command(tmp_path, capsys, what, make, expect):
    case = make(tmp_path)
    assert main(["run", str(case), "--out", str(tmp_path / "out"), "--quiet"]) == 2, what
    err = [line for line in capsys.readouterr().err.splitlines() if "CUDA" not in line]
    assert len(err) == 1 and err[0].startswith("aerowarp: error: "), err
    assert case.name in err[0] and expect in err[0], err[0]
    assert not (tmp_path / "out" / "summary.json").exists()


def test_the_writer_of_the_mutated_files_changes_nothing_else():
    """The control: each shipped case written back unmutated reads as the same case (so
    the refusals above are the mutations', not the writer's)."""
    for path in CASES:
        text = dump(tomllib.loads(path.read_text()))
        a, b = C.parse_case(path.read_text(), str(path)), C.parse_case(text, str(path))
        assert a == b, path.name
