"""The program library (olp_core.plan.library): signatures, storage (SQLite and a real
PostgreSQL server), and a verified plan made twice, the second time from the library."""

from __future__ import annotations

import os
import random
import time
from pathlib import Path

import numpy as np
import pytest

from olp_core.context import StageContext
from olp_core.domain import (Block, BlockGeometry, Cell, GeometryClass, Mesh, RobotMount, RobotSequence, Seam,
                             SeamSet, SeamVisit, Sequence, TeachingPoint)
from olp_core.plan.library import look_up, stored_seams
from olp_core.plan.library_signature import block_signature, exact_match, seam_shapes, topology_match
from olp_core.plan.library_store import ProgramLibrary, library_url
from olp_core.plan.repair import SeamHint
from olp_core.plan.torch_variants import TorchVariant

pytest.importorskip("sqlalchemy")


def _seam(sid: str, start, end, cls=GeometryClass.HORIZONTAL_LINE, case=1, rpy=(180.0, 0.0, 0.0)) -> Seam:
    from olp_core.geometry.rotations import matrix_from_rpy_deg

    z = matrix_from_rpy_deg(*rpy)[:, 2]
    tp = lambda role, p: TeachingPoint(role=role, position=tuple(float(c) for c in p), rpy_deg=rpy)  # noqa: E731
    return Seam(id=sid, joint="J-1", position="H", geometry_class=cls, torch_case=case,
                length_mm=float(np.linalg.norm(np.subtract(end, start))), thickness_mm=12.0, torch=tuple(z),
                points=[tp("start", start), tp("end", end)], approach=tp("approach", np.subtract(start, 100 * z)),
                retreat=tp("retreat", np.subtract(end, 100 * z)))


def _frame_block(lx: float = 2000.0, ly: float = 800.0, stiffener_x: float = 1400.0) -> list[Seam]:
    """A rectangle of four floor fillets meeting at their ends, two vertical seams at two
    corners and an off-centre stiffener fillet across: asymmetric, so its frame is unique."""
    H, V = GeometryClass.HORIZONTAL_LINE, GeometryClass.VERTICAL_LINE
    return [_seam("W-1", (0, 0, 0), (lx, 0, 0)), _seam("W-2", (lx, 0, 0), (lx, ly, 0)),
            _seam("W-3", (lx, ly, 0), (0, ly, 0)), _seam("W-4", (0, ly, 0), (0, 0, 0)),
            _seam("W-5", (0, 0, 0), (0, 0, 300), V, 2), _seam("W-6", (lx, ly, 0), (lx, ly, 300), V, 2),
            _seam("W-7", (stiffener_x, 10, 0), (stiffener_x, ly - 10, 0), H, 4)]


def _moved(seams: list[Seam], angle_deg: float, shift, shuffle_seed: int | None = 1) -> list[Seam]:
    """``seams`` turned about z by ``angle_deg`` and shifted by ``shift`` (mm), in another order."""
    a = np.radians(angle_deg)
    r = np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])
    out = [_seam(f"X-{s.id}", r @ np.asarray(s.points[0].position) + shift, r @ np.asarray(s.points[-1].position)
                 + shift, s.geometry_class, s.torch_case) for s in seams]
    if shuffle_seed is not None:
        random.Random(shuffle_seed).shuffle(out)
    return out


def _sig(seams):
    return block_signature(seam_shapes(seams))


def test_a_rotated_translated_shuffled_copy_matches_exactly_seam_for_seam():
    base = _frame_block()
    a = _sig(base)
    for angle, shift in ((90.0, (5000.0, -300.0, 0.0)), (37.5, (-1234.5, 777.0, 0.0)), (180.0, (0.0, 0.0, 0.0)),
                         (-123.0, (10.0, 20.0, 0.0))):
        moved = _moved(base, angle, shift)
        b = _sig(moved)
        assert b.topology_hash() == a.topology_hash()
        assert b.signature_hash() == a.signature_hash()
        m = exact_match(a, b)
        assert m is not None and len(m) == 7
        assert {b.ids[x.new]: a.ids[x.stored] for x in m} == {f"X-{s.id}": s.id for s in base}
        assert not any(x.reversed for x in m)
    # the same seams, one of them running the other way: matched, and marked reversed
    flipped = [s if s.id != "W-7" else _seam("W-7", s.points[-1].position, s.points[0].position,
                                             s.geometry_class, s.torch_case) for s in base]
    m = exact_match(a, _sig(flipped))
    assert m is not None and [x.reversed for x in m if a.ids[x.stored] == "W-7"] == [True]
    # the canonical order does not depend on the placement or the file order
    b = _sig(_moved(base, 64.0, (300.0, 300.0, 0.0), shuffle_seed=7))
    assert [b.ids[i][2:] for i in b.canonical_order()] == [a.ids[i] for i in a.canonical_order()]


def test_a_seam_moved_5_mm_is_no_exact_match_but_the_same_form():
    a = _sig(_frame_block())
    moved = _sig(_frame_block(stiffener_x=1405.0))
    assert exact_match(a, moved) is None
    assert exact_match(a, _sig(_frame_block(stiffener_x=1400.3))) is not None  # within 0.5 mm
    m = topology_match(a, moved)
    assert m is not None and {moved.ids[x.new]: a.ids[x.stored] for x in m} == {f"W-{k}": f"W-{k}" for k in
                                                                                 range(1, 8)}


def test_a_block_scaled_0_8_along_x_is_the_variable_form():
    base = _frame_block()
    scaled = _moved(_frame_block(lx=1600.0, stiffener_x=1120.0), 90.0, (4000.0, 0.0, 0.0))
    a, b = _sig(base), _sig(scaled)
    assert exact_match(a, b) is None
    assert b.topology_hash() == a.topology_hash()
    m = topology_match(a, b)
    assert m is not None and {b.ids[x.new]: a.ids[x.stored] for x in m} == {f"X-{s.id}": s.id for s in base}
    # another topology: the stiffener meeting the rectangle's side is not the same form
    other = _frame_block()
    other[6] = _seam("W-7", (1400, 0, 0), (1400, 790, 0), GeometryClass.HORIZONTAL_LINE, 4)
    assert _sig(other).topology_hash() != a.topology_hash() or topology_match(a, _sig(other)) is None


ATTITUDES = {"W-1": SeamHint(TorchVariant(roll_deg=60.0), 2), "W-2": SeamHint(TorchVariant()),
             "W-3": SeamHint(TorchVariant(work_deg=-7.5, travel_deg=10.0, lift_mm=300.0)),
             "W-5": SeamHint(TorchVariant(roll_deg=-30.0, trim_end_mm=20.0), 1, "tool: R1/gas_nozzle 0.4 mm"),
             "W-6": SeamHint(TorchVariant(ease_deg=5.0), 3), "W-7": SeamHint(TorchVariant(trim_start_mm=10.0))}
SKIPPED = {"W-4": ("no collision-free, reachable way among 32 tried", "search")}


def _store_and_look_up(url: str):
    base = _frame_block()
    with ProgramLibrary(url) as lib:
        [look] = look_up(lib, [("frame", [s.id for s in base])], base, "ctx")
        assert look.reuse == "new" and look.hints == {}
        lib.store("frame", look.sig, "ctx", 12.5, ["R1"], ["fanuc_m6ib"], stored_seams(look, ATTITUDES, SKIPPED))
    with ProgramLibrary(url) as lib:
        # the same block elsewhere on the floor, in another file order: every stored attitude, by seam
        moved = _moved(base, 90.0, (6000.0, 1000.0, 0.0))
        [look] = look_up(lib, [("frame-2", [s.id for s in moved])], moved, "ctx")
        assert look.reuse == "exact" and look.stored.name == "frame" and look.stored.plan_s == 12.5
        assert look.hints == {f"X-{k}": v for k, v in ATTITUDES.items()}
        assert look.leave == {}  # moved: the seam no attitude reached may reach now
        # the very same block, cell and options: the seam left to the welders is left again
        [same] = look_up(lib, [("frame", [s.id for s in base])], base, "ctx")
        assert same.leave == {"W-4": SKIPPED["W-4"][0]}
        [other_ctx] = look_up(lib, [("frame", [s.id for s in base])], base, "other options")
        assert other_ctx.reuse == "exact" and other_ctx.leave == {}
        # a resized block: the variable form, every matched seam hinted with its stored attitude
        scaled = _frame_block(lx=1600.0, stiffener_x=1120.0)
        [var] = look_up(lib, [("frame-small", [s.id for s in scaled])], scaled, "ctx")
        assert var.reuse == "variable form" and var.hints == ATTITUDES
        # a seam stored running the other way: its trims swap ends
        flipped = [s if s.id != "W-7" else _seam("W-7", s.points[-1].position, s.points[0].position,
                                                 s.geometry_class, s.torch_case) for s in base]
        [f] = look_up(lib, [("frame", [s.id for s in flipped])], flipped, "ctx")
        assert f.hints["W-7"].variant == TorchVariant(trim_end_mm=10.0)
        # nothing like it
        odd = [_seam("W-1", (0, 0, 0), (500, 0, 0))]
        [new] = look_up(lib, [("odd", ["W-1"])], odd, "ctx")
        assert new.reuse == "new" and new.hints == {}


def test_an_exact_match_does_not_hang_on_the_topology_threshold(tmp_path):
    # the stiffener's end 1.8 mm from the rectangle's side (a T joint), then 2.2 mm: the
    # topology hashes differ, the seams are still equal within 0.5 mm
    a, b = _frame_block(ly=800.0), _frame_block(ly=800.0)
    a[6] = _seam("W-7", (1400, 1.8, 0), (1400, 700, 0), GeometryClass.HORIZONTAL_LINE, 4)
    b[6] = _seam("W-7", (1400, 2.2, 0), (1400, 700, 0), GeometryClass.HORIZONTAL_LINE, 4)
    assert _sig(a).topology_hash() != _sig(b).topology_hash()
    with ProgramLibrary(library_url("l.sqlite", tmp_path)) as lib:
        [look] = look_up(lib, [("a", [s.id for s in a])], a, "ctx")
        lib.store("a", look.sig, "ctx", 1.0, ["R1"], ["m"], stored_seams(look, ATTITUDES, SKIPPED))
        [found] = look_up(lib, [("b", [s.id for s in b])], b, "ctx")
    assert found.reuse == "exact" and found.hints == ATTITUDES


def test_store_and_look_up_in_a_sqlite_file(tmp_path):
    url = library_url("lib/programs.sqlite", tmp_path)
    assert url == f"sqlite:///{tmp_path.resolve()}/lib/programs.sqlite"
    _store_and_look_up(url)
    assert (tmp_path / "lib" / "programs.sqlite").stat().st_size > 0


@pytest.fixture
def postgres_url():
    url = os.environ.get("OLP_TEST_POSTGRES_URL")
    if not url:
        if os.environ.get("CI"):
            pytest.fail("OLP_TEST_POSTGRES_URL is not set under CI (.ci/postgres.sh sets it)")
        pytest.skip("no PostgreSQL server (OLP_TEST_POSTGRES_URL unset)")
    pytest.importorskip("psycopg")
    import sqlalchemy as sa

    eng = sa.create_engine(url)
    with eng.begin() as c:
        for t in ("olp_library_seams", "olp_library_blocks", "olp_library_schema"):
            c.execute(sa.text(f"DROP TABLE IF EXISTS {t}"))
    eng.dispose()
    return url


def test_store_and_look_up_in_postgresql(postgres_url):
    _store_and_look_up(postgres_url)
    import sqlalchemy as sa

    eng = sa.create_engine(postgres_url)
    with eng.connect() as c:
        assert c.execute(sa.text("SELECT count(*) FROM olp_library_blocks")).scalar() == 1
        assert c.execute(sa.text("SELECT count(*) FROM olp_library_seams")).scalar() == 7
        assert c.execute(sa.text("SELECT version FROM olp_library_schema")).scalar() == 1
    eng.dispose()


@pytest.mark.parametrize("server", ["sqlite", "postgresql"])
def test_two_writers_at_once_store_whole_blocks(tmp_path, server, request):
    from concurrent.futures import ThreadPoolExecutor

    url = library_url(str(tmp_path / "l.sqlite"), tmp_path) if server == "sqlite" else \
        request.getfixturevalue("postgres_url")
    base = _frame_block()

    def write(k: int) -> int:
        with ProgramLibrary(url) as lib:
            sig = _sig(base)
            from olp_core.plan.library import MemberLookup

            look = MemberLookup(name=f"b{k}", seams=base, sig=sig)
            return lib.store(f"b{k}", sig, "ctx", float(k), ["R1"], ["m"], stored_seams(look, ATTITUDES, SKIPPED))

    with ThreadPoolExecutor(4) as ex:
        ids = list(ex.map(write, range(8)))
    assert sorted(ids) == list(range(1, 9))
    with ProgramLibrary(url) as lib:
        cands = lib.candidates(topology_hash=_sig(base).topology_hash())
        assert len(cands) == 8 and all(len(c.seams) == 7 for c in cands)


def test_a_bad_library_url_is_one_clear_line(tmp_path):
    from olp_core.errors import UserInputError

    with pytest.raises(UserInputError, match="not a database URL"):
        ProgramLibrary("nosuchdialect://x/y")
    pytest.importorskip("psycopg")
    with pytest.raises(UserInputError, match="cannot open the database") as e:  # no server listens on port 1
        ProgramLibrary("postgresql+psycopg://yard:secret@127.0.0.1:1/programs")
    assert "secret" not in str(e.value) and "\n" not in str(e.value)


# --- a verified plan made twice --------------------------------------------------------------

FLOOR = (450.0, -2000.0, -20.0), (2000.0, 2000.0, 0.0)


def _box(name: str, lo, hi) -> Mesh:
    x0, y0, z0 = lo
    x1, y1, z1 = hi
    v = [(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0), (x0, y0, z1), (x1, y0, z1), (x1, y1, z1),
         (x0, y1, z1)]
    f = [(0, 2, 1), (0, 3, 2), (4, 5, 6), (4, 6, 7), (0, 1, 5), (0, 5, 4), (1, 2, 6), (1, 6, 5), (2, 3, 7),
         (2, 7, 6), (3, 0, 4), (3, 4, 7)]
    return Mesh(name=name, vertices=v, faces=f)


def _plan(tmp_path: Path, sx: float = 1.0, **options):
    """A FANUC M-6iB at the origin: a seam beside a wall (the nominal wrist hits it: a
    roll mends it), a free seam, and a seam in a slot no attitude enters; ``sx``: the
    block (plates and seams) scaled by this along x about x = 800 mm."""
    from olp_core.plan.standard import StandardPlanner
    from olp_core.plugins import load_plugins
    from olp_core.stages import PlanInputs

    cell = Cell(robots=[RobotMount(name="R1", model="fanuc_m6ib", base=(0.0, 0.0, 450.0, 0.0))])
    ctx = StageContext(cell=cell, out_dir=tmp_path, job_dir=tmp_path, plugins=load_plugins())
    def x(v: float) -> float:
        return 800.0 + sx * (v - 800.0)

    def box(name, lo, hi):
        return _box(name, (x(lo[0]), *lo[1:]), (x(hi[0]), *hi[1:]))

    plates = [_box("FLOOR", *FLOOR), box("WALL", (650.0, -400.0, 0.0), (670.0, 400.0, 400.0)),
              box("SLOT-A", (950.0, 500.0, 0.0), (970.0, 900.0, 500.0)),
              box("SLOT-B", (1030.0, 500.0, 0.0), (1050.0, 900.0, 500.0))]
    seams = [_seam("W-1", (800.0, -150.0, 0.0), (800.0, 150.0, 0.0)),
             _seam("W-2", (x(600.0), 500.0, 0.0), (x(600.0), 700.0, 0.0)),
             _seam("W-3", (x(1000.0), 550.0, 0.0), (x(1000.0), 850.0, 0.0))]
    block = Block(name="b", geometry=BlockGeometry(meshes=plates))
    ss = SeamSet(block="b", classifier="test", seams=seams)
    seq = Sequence(sequencer="test", robots=[RobotSequence(robot="R1", visits=[SeamVisit(seam=s.id) for s in seams])])
    opts = StandardPlanner.Options(touch=False, verify=True, workers=1,
                                   torch_window={"max_variants": 12, "alternatives": 2}, **options)
    t0 = time.perf_counter()
    plan = StandardPlanner(opts).run(PlanInputs(block, ss, seq), ctx)
    return plan, time.perf_counter() - t0


def _simulated(plan) -> dict[str, int]:
    return {s.seam: s.attempts for r in plan.robots for s in r.seams}


def test_a_second_plan_from_the_library_keeps_every_seam_at_once_and_the_same_programs(tmp_path):
    pytest.importorskip("fcl")
    plain, t_plain = _plan(tmp_path / "plain")
    assert '"library"' not in plain.model_dump_json()  # no library: the plan as before, byte for byte
    first, t1 = _plan(tmp_path / "one", library="programs.sqlite")
    assert (tmp_path / "one" / "programs.sqlite").exists()
    # the library changes nothing the first time
    assert [p.model_dump_json() for p in first.programs] == [p.model_dump_json() for p in plain.programs]
    assert first.skipped == plain.skipped
    [u1] = first.library
    assert (u1.reuse, u1.hinted, u1.stored, u1.seams) == ("new", 0, True, 3)
    tries = _simulated(first)
    assert tries["W-1"] >= 2 and tries["W-2"] == 1  # the wall's seam needed a search
    assert [s.seam for s in first.skipped] == ["W-3"]

    (tmp_path / "two").mkdir()
    (tmp_path / "two" / "programs.sqlite").write_bytes((tmp_path / "one" / "programs.sqlite").read_bytes())
    second, t2 = _plan(tmp_path / "two", library="programs.sqlite")
    [u2] = second.library
    assert (u2.reuse, u2.stored_block, u2.hinted, u2.kept_first, u2.left_from_library) == ("exact", "b", 2, 2, 1)
    # every kept seam at its first simulated attempt (kept_first); W-1's attempts also count the
    # tool filter's verdict on its roll-0 tilt, asked before any simulation
    again = _simulated(second)
    assert again["W-2"] == 1 and again["W-1"] <= 2 < tries["W-1"]
    assert [p.model_dump_json() for p in second.programs] == [p.model_dump_json() for p in first.programs]
    assert [s.model_dump() for s in second.skipped] == [s.model_dump() for s in first.skipped]
    assert u2.plan_s < u1.plan_s and u2.saved_s == pytest.approx(u2.stored_plan_s - u2.plan_s, abs=2e-3)
    assert u2.stored_plan_s == pytest.approx(u1.plan_s, abs=2e-3)
    assert not u2.stored  # an exact match is not stored again
    from olp_core.plan.report import plan_sections

    [_, lib] = plan_sections(second)
    assert lib.key == "library" and lib.table.rows[0][:7] == ["b", "exact", "b", "3", "2", "2", "1"]
    assert lib.data["reused"] == 1 and lib.data["saved_s"] > 0

    # the block scaled 0.8 along x: the variable form; both kept seams are tried with their
    # stored attitudes first, the slot's seam is searched again (it is another block)
    small, _ = _plan(tmp_path / "two", sx=0.8, library="programs.sqlite")
    [u3] = small.library
    assert (u3.reuse, u3.stored_block, u3.hinted, u3.left_from_library, u3.stored) == ("variable form", "b", 2, 0,
                                                                                      True)
    # W-2 keeps its stored attitude at once; the wall is 104 mm from W-1 now (130 mm before):
    # its stored roll is tried first, collides, and the search goes on to one that is free
    kept = {s.seam: s.attitude for r in small.robots for s in r.seams}
    stored = {s.seam: s.attitude for r in first.robots for s in r.seams}
    assert u3.kept_first == 1 and kept["W-2"] == stored["W-2"] == "nominal"
    assert kept["W-1"].startswith("roll ") and kept["W-1"] != stored["W-1"]
    assert [s.seam for s in small.skipped] == ["W-3"]


def test_a_job_names_its_library_and_the_report_says_what_was_reused(tmp_path):
    import json

    from olp_core.jobs import load_job
    from olp_core.runner import run_job
    from olp_core.testing import TOY_JOB, toy_plugins, write_toy_job

    job = TOY_JOB.replace("verify: false", "verify: true\n      library: db/programs.sqlite\n"
                          "      torch_window: {max_variants: 2, trim_mm: []}")
    path = write_toy_job(tmp_path, job=job)
    a = run_job(load_job(path), toy_plugins(), out=tmp_path / "a", allow_issues=True)
    assert (tmp_path / "db" / "programs.sqlite").exists()  # relative to the job file
    s1 = json.loads((tmp_path / "a" / "summary.json").read_text())["sections"]["library"]
    assert [(b["block"], b["reuse"], b["seams"], b["stored"]) for b in s1["blocks"]] == [("block", "new", 2, True)]
    b = run_job(load_job(path), toy_plugins(), out=tmp_path / "b", allow_issues=True)
    s2 = json.loads((tmp_path / "b" / "summary.json").read_text())["sections"]["library"]
    [u] = s2["blocks"]
    # the toy arm reaches neither seam: the same block, cell and options leave both to the welders unsearched
    assert (u["reuse"], u["stored_block"], u["left_from_library"], u["stored"]) == ("exact", "block", 2, False)
    assert s2["reused"] == 1
    plan_a = json.loads((tmp_path / "a" / "artifacts" / "plan.json").read_text())
    plan_b = json.loads((tmp_path / "b" / "artifacts" / "plan.json").read_text())
    assert plan_a["skipped"] == plan_b["skipped"] and len(plan_a["skipped"]) == 2
    assert a.summary["exit_code"] == b.summary["exit_code"]


def test_each_member_of_a_floor_is_looked_up_on_its_own(tmp_path):
    from olp_core.plan.library import library_uses, member_seams

    base = _frame_block()
    moved = _moved(base, 90.0, (9000.0, 0.0, 0.0), shuffle_seed=None)
    split = [_seam("Z-1/1", (0, 0, 0), (400, 0, 0)), _seam("Z-1/2", (400, 0, 0), (900, 0, 0))]
    assert [s.id for s in member_seams(split + base, ["Z-1"])] == ["Z-1/1", "Z-1/2"]
    url = library_url("l.sqlite", tmp_path)
    with ProgramLibrary(url) as lib:
        [look] = look_up(lib, [("A", [s.id for s in base])], base, "ctx")
        lib.store("A", look.sig, "ctx", 30.0, ["R1"], ["m"], stored_seams(look, ATTITUDES, SKIPPED))
        looks = look_up(lib, [("A2", [s.id for s in base]), ("B", [s.id for s in moved]),
                              ("C", ["Z-1"])], base + moved + split, "ctx")
    assert [(x.name, x.reuse, len(x.seams), len(x.hints)) for x in looks] == [
        ("A2", "exact", 7, 6), ("B", "exact", 7, 6), ("C", "new", 2, 0)]
    first = {"W-1": (ATTITUDES["W-1"].variant, 1), "X-W-1": (ATTITUDES["W-1"].variant, 3)}
    uses = library_uses(looks, first, 16.0, {"C": 3})
    assert [(u.block, u.kept_first, u.plan_s, u.stored_plan_s, u.saved_s, u.stored) for u in uses] == [
        ("A2", 1, 7.0, 30.0, 23.0, False), ("B", 0, 7.0, 30.0, 23.0, False), ("C", 0, 2.0, None, None, True)]


FLOOR_JOB = """\
name: floor2
seed: 3
cell:
  robots:
    - name: R1
      model: toy-arm
stages:
  - stage: read
    use: toy
    blocks:
      - {name: A, input: a.toy, placement: {x_mm: 0.0, y_mm: 0.0}}
      - {name: B, input: b.toy, placement: {x_mm: 3000.0, y_mm: 0.0, rz_deg: 90.0}}
  - stage: classify
    use: toy
  - stage: sequence
    use: as-read
  - stage: plan
    use: standard
    options: {verify: true, library: programs.sqlite, torch_window: {max_variants: 2, trim_mm: []}}
  - stage: write
    use: toy
"""


def test_a_floor_stores_and_reuses_each_of_its_blocks_on_its_own(tmp_path):
    import json

    from olp_core.jobs import load_job
    from olp_core.runner import run_job
    from olp_core.testing import TOY_CAD, toy_plugins

    for name in ("a.toy", "b.toy"):
        (tmp_path / name).write_text(TOY_CAD)
    job = tmp_path / "job.yaml"
    job.write_text(FLOOR_JOB)

    def library_rows(out: str):
        run_job(load_job(job), toy_plugins(), out=tmp_path / out, allow_issues=True)
        sec = json.loads((tmp_path / out / "summary.json").read_text())["sections"]["library"]
        return [(b["block"], b["reuse"], b["seams"], b["stored"]) for b in sec["blocks"]]

    # the blocks of the floor, not the floor: each looked up and stored under its own name
    assert library_rows("one") == [("A", "new", 2, True), ("B", "new", 2, True)]
    # the next day: each block is the one stored (B turned 90 degrees and 3 m away is the same block)
    assert library_rows("two") == [("A", "exact", 2, False), ("B", "exact", 2, False)]
