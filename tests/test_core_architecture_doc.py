"""Docs as tests: docs/architecture.md draws the pipeline from the stage table."""

from __future__ import annotations

from pathlib import Path

from olp_core.pipeline import STAGES, markdown_table, mermaid_diagram

DOC = (Path(__file__).resolve().parents[1] / "docs" / "architecture.md").read_text(encoding="utf-8")


def test_the_picture_is_the_stage_table():
    assert f"```mermaid\n{mermaid_diagram()}\n```" in DOC


def test_the_table_is_the_stage_table():
    assert markdown_table() in DOC


def test_the_picture_has_one_node_per_stage_and_an_arrow_per_input():
    diagram = mermaid_diagram()
    for s in STAGES:
        assert f'    {s.name}["<b>{s.name}</b><br/>{s.base.__name__}<br/>{s.hook}' in diagram
    arrows = [ln for ln in diagram.splitlines() if "-->" in ln or "-.->" in ln]
    assert len(arrows) == sum(len(s.input_fields()) for s in STAGES)
    assert "    sequence -->|sequence| plan" in diagram and "    check -.->|check| scene" in diagram
