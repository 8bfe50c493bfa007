"""The program library: a block identical to a programmed one reuses its program's torch
attitudes; a block of the same shape and other sizes gets them on its own seams (seed 1
Fig. 3's variable form).

The expensive part of a verified plan (:mod:`olp_core.plan.verified`) is the search for
each seam's torch attitude. A kept attitude (:class:`~olp_core.plan.torch_variants.TorchVariant`:
roll, work and travel angle about the seam's own directions, lift, ease, trims) is
relative to the seam's own frame, so it transfers under a rigid motion of the block. The
library stores per programmed block its signature (:mod:`olp_core.plan.library_signature`)
and per seam, by canonical index, the kept attitude and way to weld it, the trims and
whether the plan left it to the welders (:mod:`olp_core.plan.library_store`).

On a later plan every block (each member of a multi-block job: a name and its weld ids)
is looked up:

- **exact** (the seams equal up to a rigid motion in the xy plane and a rotation about z,
  within ``tol_mm``): every seam's stored attitude is tried first (the planner's hints),
  so a seam is kept at the first attempt; when the block also lies at the same place in
  the same cell with the same planner options and plates (``context_hash``), the seams
  the stored plan found no safe attitude for are left to the welders without searching
  again (the planner is deterministic: the search would fail as it did);
- **variable form** (same seam topology, other sizes): the stored attitudes are tried
  first on the matched seams;
- **new**: planned as usual.

Every visit kept is still simulated and swept by the planner and verified by the check
stage: the library only changes what is tried first. A block without an exact match is
stored after its plan (one transaction). Units: mm, s.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass, field, replace
from typing import TYPE_CHECKING, Any, Sequence

from olp_core.domain.plan import LibraryUse
from olp_core.plan.library_signature import (BlockSignature, SeamMatch, block_signature, exact_match, seam_shapes,
                                             topology_match)
from olp_core.plan.library_store import ProgramLibrary, StoredBlock, StoredSeam
from olp_core.plan.repair import SeamHint
from olp_core.plan.torch_variants import TorchVariant

if TYPE_CHECKING:
    from olp_core.domain import Block, Seam

TOLERANCE_MM = 0.5
"""Seam end points equal within this, mm."""


@dataclass
class MemberLookup:
    """One block (member) of the plan and what the library had for it."""

    name: str
    seams: list["Seam"]
    sig: BlockSignature
    reuse: str = "new"
    stored: StoredBlock | None = None
    hints: dict[str, SeamHint] = field(default_factory=dict)
    leave: dict[str, str] = field(default_factory=dict)


def context_hash(cell: Any, options: Any, block: "Block", models: list[str]) -> str:
    """The cell, planner options (but the library and worker count), robot models and
    plates a plan was made with: equal hashes and equal seams at the same place give
    the same plan."""
    import numpy as np

    h = hashlib.sha256()
    h.update(json.dumps({"cell": cell.model_dump(mode="json"), "models": models,
                         "options": options.model_dump(mode="json", exclude={"library", "workers"})},
                        sort_keys=True).encode())
    for m in block.geometry.meshes:
        h.update(m.name.encode())
        h.update(np.round(np.asarray(m.vertices, float), 2).tobytes())
        h.update(np.asarray(m.faces, np.int64).tobytes())
    return h.hexdigest()


def member_seams(seams: Sequence["Seam"], weld_ids: Sequence[str]) -> list["Seam"]:
    """The seams of the welds ``weld_ids`` (a seam split at a zone border, ``W-12/1``, is its weld's)."""
    ids = set(weld_ids)
    return [s for s in seams if s.id in ids or s.id.split("/", 1)[0] in ids]


def _hint(stored: StoredSeam, m: SeamMatch) -> SeamHint | None:
    if stored.attitude is None:
        return None
    a = dict(stored.attitude)
    alternative = int(a.pop("alternative", 1))
    v = TorchVariant(**a)
    if m.reversed:  # the seam runs the other way round: its forward start is the stored end
        v = replace(v, trim_start_mm=v.trim_end_mm, trim_end_mm=v.trim_start_mm)
    return SeamHint(v, alternative, stored.trim_reason)


def _same_place(stored: BlockSignature, new: BlockSignature, matches: list[SeamMatch], tol_mm: float) -> bool:
    """Whether the matched seams lie at the same place in {W} (no motion between the blocks)."""
    import numpy as np

    def world(sig: BlockSignature, pts: np.ndarray) -> np.ndarray:
        c, s = np.cos(sig.frame[3]), np.sin(sig.frame[3])
        r = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        return pts @ r.T + np.asarray(sig.frame[:3])

    ws, we = world(stored, stored.starts), world(stored, stored.ends)
    ns, ne = world(new, new.starts), world(new, new.ends)
    for m in matches:
        a, b = (we[m.stored], ws[m.stored]) if m.reversed else (ws[m.stored], we[m.stored])
        if max(np.linalg.norm(ns[m.new] - a), np.linalg.norm(ne[m.new] - b)) > tol_mm:
            return False
    return True


def look_up(lib: ProgramLibrary, members: Sequence[tuple[str, Sequence[str]]], seams: Sequence["Seam"],
            context: str, tol_mm: float = TOLERANCE_MM) -> list[MemberLookup]:
    """Per member (name, weld ids) what the library holds for it (see the module)."""
    out = []
    for name, weld_ids in members:
        mine = member_seams(seams, weld_ids)
        sig = block_signature(seam_shapes(mine))
        look = MemberLookup(name=name, seams=mine, sig=sig)
        out.append(look)
        if not mine:
            continue
        found: tuple[str, StoredBlock, list[SeamMatch]] | None = None
        # exact: every block with as many seams (not only those of the same topology hash,
        # whose edges an end point near JOIN_MM from another may tip)
        for cand in lib.candidates(seam_count=len(mine)):
            m = exact_match(cand.signature, sig, tol_mm)
            if m is not None:
                found = ("exact", cand, m)
                break
        if found is None:
            for cand in lib.candidates(topology_hash=sig.topology_hash()):
                m = topology_match(cand.signature, sig)
                if m is not None:
                    found = ("variable form", cand, m)
                    break
        if found is None:
            continue
        look.reuse, look.stored, matches = found
        same = look.reuse == "exact" and look.stored.context_hash == context and _same_place(
            look.stored.signature, sig, matches, tol_mm)
        for m in matches:
            st = look.stored.seams.get(m.stored)
            if st is None:
                continue
            seam_id = sig.ids[m.new]
            h = _hint(st, m)
            if h is not None:
                look.hints[seam_id] = h
            elif same and st.manual_kind == "search" and st.manual_reason:
                look.leave[seam_id] = st.manual_reason
    return out


def stored_seams(look: MemberLookup, kept: dict[str, SeamHint], skipped: dict[str, tuple[str, str]]
                 ) -> list[StoredSeam]:
    """The seams of ``look``'s block by canonical index: ``kept`` seam → its attitude
    (in any round of the plan), ``skipped`` seam → (why, ``search``/``robots``/``case3``)."""
    out = []
    for idx, i in enumerate(look.sig.canonical_order()):
        sid = look.sig.ids[i]
        k = kept.get(sid)
        why, kind = skipped.get(sid, (None, None))
        attitude = None
        if k is not None:
            attitude = {**asdict(k.variant), "alternative": k.alternative}
        out.append(StoredSeam(index=idx, attitude=attitude,
                              trims=(0.0, 0.0) if k is None else (k.variant.trim_start_mm, k.variant.trim_end_mm),
                              trim_reason=None if k is None else k.trim_reason, manual_reason=why, manual_kind=kind))
    return out


def library_uses(looks: list[MemberLookup], first_attempts: dict[str, tuple[TorchVariant, int]], plan_s: float,
                 stored_ids: dict[str, int]) -> list[LibraryUse]:
    """The plan's ``library`` entries. ``first_attempts``: seam → (kept attitude, simulated
    attempts) in the plan's first round; the plan's seconds are shared among the blocks
    by their seams."""
    total = sum(len(x.seams) for x in looks) or 1
    out = []
    for x in looks:
        share = plan_s * len(x.seams) / total
        first = sum(1 for sid, h in x.hints.items()
                    if sid in first_attempts and first_attempts[sid] == (h.variant, 1))
        stored_s = None if x.stored is None else round(x.stored.plan_s, 3)
        out.append(LibraryUse(
            block=x.name, reuse=x.reuse, stored_block=None if x.stored is None else x.stored.name,
            stored_id=None if x.stored is None else x.stored.id, seams=len(x.seams), hinted=len(x.hints),
            kept_first=first, left_from_library=len(x.leave), plan_s=round(share, 3), stored_plan_s=stored_s,
            saved_s=None if stored_s is None else round(stored_s - share, 3), stored=x.name in stored_ids))
    return out
