"""The program library's storage: SQLAlchemy Core, a SQLite file by default, any
SQLAlchemy URL where a yard shares one server (PostgreSQL: ``postgresql+psycopg://…``).

Tables (schema version :data:`SCHEMA_VERSION`, in ``olp_library_schema``):

- ``olp_library_blocks``: ``id``, ``name``, ``signature_hash``, ``topology_hash``
  (:mod:`olp_core.plan.library_signature`), ``seam_count``, ``context_hash`` (the cell and planner
  options the plan was made with), ``created`` (UTC, ISO 8601), ``plan_s`` (the plan
  stage's seconds for the block, s), ``robots`` and ``models`` (JSON lists),
  ``signature`` (JSON: the seams in the canonical frame, mm);
- ``olp_library_seams``: ``block_id``, ``canonical_index``, ``attitude`` (JSON: the
  kept :class:`~olp_core.plan.torch_variants.TorchVariant`'s fields and the way
  ``alternative``; null when the seam was left to the welders), ``trims`` (JSON [start
  mm, end mm] and the reason), ``manual_reason`` (why the plan left the seam to the
  welders, else null), ``manual_kind`` (``search``: no attitude was safe; ``robots``:
  left out where two robots would meet).

One transaction per block: concurrent writers (several runs on one server) never see a
half-written block. SQLAlchemy is imported here only, when a job names a library.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

from olp_core.errors import UserInputError
from olp_core.plan.library_signature import BlockSignature

SCHEMA_VERSION = 1


@dataclass(frozen=True)
class StoredSeam:
    """One seam of a stored block, by its canonical index."""

    index: int
    attitude: dict | None
    """The kept TorchVariant's fields and ``alternative``; None: left to the welders."""
    trims: tuple[float, float] = (0.0, 0.0)
    trim_reason: str | None = None
    manual_reason: str | None = None
    manual_kind: str | None = None
    """``search`` (no attitude was safe), ``robots`` (left out where two robots would meet)."""


@dataclass(frozen=True)
class StoredBlock:
    id: int
    name: str
    plan_s: float
    context_hash: str
    signature: BlockSignature
    seams: dict[int, StoredSeam]
    robots: list[str]
    models: list[str]


def library_url(where: str, base: Path) -> str:
    """A SQLAlchemy URL from the ``library`` option: a URL as given, else a SQLite file
    (relative to ``base``, the job file's folder)."""
    if "://" in where:
        return where
    p = Path(where)
    p = p if p.is_absolute() else base / p
    return f"sqlite:///{p.resolve()}"


def shown_url(url: str) -> str:
    """``url`` with its password hidden (for messages and the report)."""
    try:
        import sqlalchemy as sa

        return sa.make_url(url).render_as_string(hide_password=True)
    except Exception:  # not a URL SQLAlchemy parses: nothing to hide
        return url


class ProgramLibrary:
    """The blocks programmed so far, at ``url`` (tables created when absent)."""

    def __init__(self, url: str) -> None:
        import sqlalchemy as sa

        self.url = url
        self.shown = shown_url(url)
        if url.startswith("sqlite:///"):
            Path(url[len("sqlite:///"):]).parent.mkdir(parents=True, exist_ok=True)
        try:
            self.engine = sa.create_engine(url, future=True, **({"connect_args": {"timeout": 60}}
                                                                 if url.startswith("sqlite") else {}))
        except (sa.exc.ArgumentError, ImportError, ValueError) as exc:
            raise UserInputError(f"plan: library {self.shown!r}: not a database URL SQLAlchemy can open "
                                 f"({exc})") from None
        md = sa.MetaData()
        self.schema = sa.Table("olp_library_schema", md, sa.Column("version", sa.Integer, nullable=False))
        self.blocks = sa.Table(
            "olp_library_blocks", md,
            sa.Column("id", sa.Integer, primary_key=True, autoincrement=True),
            sa.Column("name", sa.String(200), nullable=False),
            sa.Column("signature_hash", sa.String(64), nullable=False, index=True),
            sa.Column("topology_hash", sa.String(64), nullable=False, index=True),
            sa.Column("context_hash", sa.String(64), nullable=False),
            sa.Column("seam_count", sa.Integer, nullable=False, index=True),
            sa.Column("created", sa.String(32), nullable=False),
            sa.Column("plan_s", sa.Float, nullable=False),
            sa.Column("robots", sa.Text, nullable=False),
            sa.Column("models", sa.Text, nullable=False),
            sa.Column("signature", sa.Text, nullable=False))
        self.seams = sa.Table(
            "olp_library_seams", md,
            sa.Column("block_id", sa.Integer, sa.ForeignKey("olp_library_blocks.id", ondelete="CASCADE"),
                      primary_key=True),
            sa.Column("canonical_index", sa.Integer, primary_key=True),
            sa.Column("attitude", sa.Text, nullable=True),
            sa.Column("trims", sa.Text, nullable=False),
            sa.Column("manual_reason", sa.Text, nullable=True),
            sa.Column("manual_kind", sa.String(16), nullable=True))
        try:
            self._create(md)
        except sa.exc.OperationalError as exc:
            raise UserInputError(f"plan: library {self.shown!r}: cannot open the database "
                                 f"({str(exc.orig).strip().splitlines()[0]})") from None

    def _create(self, md) -> None:
        import sqlalchemy as sa

        for attempt in (1, 2, 3):  # writers creating the tables at once: the losers see them the next time
            try:
                md.create_all(self.engine, checkfirst=True)
                break
            except sa.exc.DBAPIError as exc:
                if attempt == 3 or not any(w in str(exc.orig).lower() for w in ("exist", "duplicate")):
                    raise
        with self.engine.begin() as c:
            rows = c.execute(sa.select(self.schema.c.version)).scalars().all()
            if not rows:
                c.execute(self.schema.insert().values(version=SCHEMA_VERSION))
            elif max(rows) != SCHEMA_VERSION:
                raise UserInputError(f"plan: library {self.shown!r} has schema version {max(rows)}; this olp "
                                     f"reads version {SCHEMA_VERSION}")

    def candidates(self, topology_hash: str | None = None, seam_count: int | None = None) -> list[StoredBlock]:
        """The stored blocks with this topology hash and/or number of seams, newest first."""
        import sqlalchemy as sa

        b, s = self.blocks, self.seams
        q = sa.select(b)
        if topology_hash is not None:
            q = q.where(b.c.topology_hash == topology_hash)
        if seam_count is not None:
            q = q.where(b.c.seam_count == seam_count)
        with self.engine.connect() as c:
            rows = c.execute(q.order_by(b.c.id.desc())).all()
            out = []
            for r in rows:
                seams = {}
                for q in c.execute(sa.select(s).where(s.c.block_id == r.id)).all():
                    trims = json.loads(q.trims)
                    seams[q.canonical_index] = StoredSeam(
                        index=q.canonical_index, attitude=None if q.attitude is None else json.loads(q.attitude),
                        trims=(float(trims["start_mm"]), float(trims["end_mm"])), trim_reason=trims.get("reason"),
                        manual_reason=q.manual_reason, manual_kind=q.manual_kind)
                out.append(StoredBlock(id=r.id, name=r.name, plan_s=r.plan_s, context_hash=r.context_hash,
                                       signature=BlockSignature.from_json(json.loads(r.signature)), seams=seams,
                                       robots=json.loads(r.robots), models=json.loads(r.models)))
        return out

    def store(self, name: str, sig: BlockSignature, context_hash: str, plan_s: float, robots: list[str],
              models: list[str], seams: list[StoredSeam]) -> int:
        """Store one block and its seams in one transaction; its id."""
        with self.engine.begin() as c:
            res = c.execute(self.blocks.insert().values(
                name=name, signature_hash=sig.signature_hash(), topology_hash=sig.topology_hash(),
                context_hash=context_hash, seam_count=len(sig.labels),
                created=datetime.now(timezone.utc).isoformat(timespec="seconds"),
                plan_s=float(plan_s), robots=json.dumps(robots), models=json.dumps(models),
                signature=json.dumps(sig.to_json())))
            bid = int(res.inserted_primary_key[0])
            if seams:
                c.execute(self.seams.insert(), [
                    {"block_id": bid, "canonical_index": x.index,
                     "attitude": None if x.attitude is None else json.dumps(x.attitude, sort_keys=True),
                     "trims": json.dumps({"start_mm": x.trims[0], "end_mm": x.trims[1], "reason": x.trim_reason}),
                     "manual_reason": x.manual_reason, "manual_kind": x.manual_kind} for x in seams])
        return bid

    def close(self) -> None:
        self.engine.dispose()

    def __enter__(self) -> "ProgramLibrary":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()
