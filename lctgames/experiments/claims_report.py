"""docs/findings.md, written from the claims and their recorded results.

:func:`findings_markdown` turns the claim files (:func:`lctgames.experiments.claims.load_claims`)
and a results file (:func:`lctgames.experiments.claims.load_results`) into the findings page:
one table of every claim (source, verdict at the defaults, the share of the region of
unstated parameters where it holds, the parameter that decides it), then per section its
intro and per claim its sentence, its verdict with the statistic and interval, the breakdown
of the predicate, its prose (``{name}`` placeholders filled with the recorded numbers) and
its region.  Every number on the page is read from the results file, so the page can be
compared with a rerun (``lctgames claims check --quick`` against the recorded quick
verdicts; ``lctgames claims report`` against the page).
"""

from __future__ import annotations

import json
import re
from collections.abc import Mapping, Sequence

from lctgames.experiments.claims import Claim, ClaimFile
from lctgames.experiments.predicates import Outcome

__all__ = ["INTRO", "findings_markdown", "claim_prose", "anchor"]

INTRO = """\
# What reproduces and what does not

lctgames reimplements the thesis's domains as models, not its testbeds (TeamBots, the AIBO
robots, VR-Forces), and its argument as code; it does the same for Balch's (1999) learning
foraging teams and for the grid patrol of Hernández et al. (2012). Each result below is a
*claim*: a sentence of a source, the experiment that tests it (a sweep task with its
parameters) and a predicate on the experiment's records. `lctgames claims check ID` reruns
one; `--region` reruns it over the parameters the source leaves unstated. Nothing was tuned to
make a figure match.

This page is generated (`lctgames claims report --out docs/findings.md`) from the claim files
in `lctgames/data/claims/` and the results recorded in `lctgames/data/claims/results.json`;
every number on it comes from a recorded check. A verdict *holds* when the predicate's
interval (95%) lies on the claimed side of its threshold, *fails* when it lies on the other
side, and is *inconclusive* otherwise; combinations of tests are three-valued (one failing
part fails the whole). The region share is the share of the grid of unstated parameters
where the claim holds; the deciding parameter is the one whose values explain most of the
verdict's variation over that grid. The region's runs are separate from the check at the
defaults (their seeds derive from every parameter of the run, and the costly claims run
smaller experiments there), so the region's verdict at the point of the defaults can differ
from the verdict at the defaults, which is itself a measure of how firm the verdict is. A
claim is *pending* when the task cannot run its experiment yet, and a parameter of a region
is pending when the task cannot vary it yet.
"""


def anchor(cid: str) -> str:
    """The Markdown heading anchor of a claim id (GitHub's rule: lower case, punctuation
    other than ``-`` and ``_`` dropped)."""
    return re.sub(r"[^a-z0-9_\- ]", "", cid.lower()).replace(" ", "-")


def _pct(x: float | None) -> str:
    return "–" if x is None else f"{100 * x:.0f}%"


def _verdict_line(result: Mapping) -> str:
    out = Outcome.from_dict(result["outcome"])
    if out.verdict == "pending":
        return f"**pending**: {out.label}"
    detail = f" ({out.detail})" if out.detail else ""
    return f"**{out.verdict}**: {out.label}{detail}"


def _breakdown(result: Mapping, depth: int = 2) -> list[str]:
    out = Outcome.from_dict(result["outcome"])

    def walk(o: Outcome, level: int) -> list[str]:
        lines = []
        for p in o.parts:
            detail = f" ({p.detail})" if p.detail else ""
            lines.append(f"{'  ' * (level - 1)}- {p.verdict}: {p.label}{detail}")
            if level < depth:
                lines += walk(p, level + 1)
        return lines

    return walk(out, 1)


def claim_prose(claim: Claim, results: Mapping | None) -> str:
    """A claim's prose with its recorded numbers (``"(not checked yet)"`` where the results
    hold none); the placeholders were checked when the claim loaded."""
    text = " ".join(claim.prose.split())
    if not text:
        return ""
    default = (results or {}).get("default") or {}
    values = {
        name: default.get("numbers", {}).get(name, {}).get("text", "(not checked yet)")
        for name in claim.numbers
    }
    region = (results or {}).get("region")
    values["region_share"] = _pct(region["shares"]["holds"]) if region else "(no region yet)"
    values["deciding"] = (region or {}).get("deciding") or "none"
    return text.format(**values)


def _region_lines(claim: Claim, region: Mapping | None) -> list[str]:
    pending = {a.param: a.pending for a in claim.unstated if a.pending is not None}
    live = [a for a in claim.unstated if a.pending is None]
    lines = []
    for a in claim.unstated:
        vals = ", ".join(json.dumps(v) for v in a.values)
        state = f" *(pending: {a.pending})*" if a.pending else ""
        lines.append(f"- `{a.param}` ∈ {{{vals}}}, default {json.dumps(a.default)}: {a.why}{state}")
    if not live:
        return lines
    if region is None:
        return lines + ["", "Region: not run yet (`lctgames claims check --region`)."]
    sh = region["shares"]
    n = len(region["points"])
    head = (
        f"Region ({n} points): holds at {_pct(sh['holds'])}, fails at {_pct(sh['fails'])}, "
        f"inconclusive at {_pct(sh['inconclusive'])}"
    )
    if region.get("default_verdict") is not None:
        head += (
            f"; at the point of the defaults (the region's own runs) {region['default_verdict']}"
        )
    if region.get("deciding"):
        eff = region["effects"][region["deciding"]]
        by = region["by_value"][region["deciding"]]
        shares = "; ".join(
            f"{k}: holds {_pct(v['holds'])}, fails {_pct(v['fails'])}" for k, v in by.items()
        )
        head += (
            f". Deciding parameter: `{region['deciding']}` (explains {_pct(eff)} of the "
            f"verdict's variation; by value: {shares})"
        )
    else:
        head += ". The verdict is the same at every point"
    if pending:
        head += f". Not swept (pending): {', '.join(f'`{p}`' for p in pending)}"
    # a region recorded before the task could vary some of the axes covers only the others
    unswept = [a.param for a in live if a.param not in region.get("axes", {})]
    if unswept:
        head += (
            f". The recorded region sweeps {', '.join(f'`{p}`' for p in region.get('axes', {}))}"
            f" only: not swept there (at their defaults), {', '.join(f'`{p}`' for p in unswept)}"
        )
    return lines + ["", head + "."]


def _table(files: Sequence[ClaimFile], results: Mapping) -> list[str]:
    rows = [
        "| claim | source | verdict at the defaults | region: share holding | deciding parameter |",
        "|---|---|---|---|---|",
    ]
    for f in files:
        for c in f.claims:
            rec = results.get(c.id, {})
            verdict = rec.get("default", {}).get("verdict", "not checked")
            region = rec.get("region")
            if region is not None:
                share = f"{_pct(region['shares']['holds'])} of {len(region['points'])}"
                deciding = f"`{region['deciding']}`" if region.get("deciding") else "none"
            elif any(a.pending is None for a in c.unstated):
                share, deciding = "not run", ""
            elif c.unstated:
                share, deciding = "pending", ""
            else:
                share, deciding = "–", ""
            rows.append(
                f"| [{c.id}](#{anchor(c.id)}) | {c.source} | {verdict} | {share} | {deciding} |"
            )
    return rows


def findings_markdown(files: Sequence[ClaimFile], results: Mapping) -> str:
    """The findings page (Markdown) of the claim ``files`` and a results record (as
    :func:`lctgames.experiments.claims.load_results` returns it)."""
    recorded = results.get("claims", {})
    lines = [INTRO.rstrip(), "", *_table(files, recorded), ""]
    for f in files:
        lines += [f"## {f.title}", ""]
        if f.intro:
            lines += [" ".join(f.intro.split()), ""]
        for c in f.claims:
            rec = recorded.get(c.id, {})
            lines += [f"### {c.id}", "", f"*{c.source}.* {c.sentence}", ""]
            default = rec.get("default")
            if default is None:
                lines += ["Verdict at the defaults: not checked yet.", ""]
            else:
                lines += [f"Verdict at the defaults: {_verdict_line(default)}.", ""]
                parts = _breakdown(default)
                if parts:
                    lines += [*parts, ""]
            prose = claim_prose(c, rec)
            if prose:
                lines += [prose, ""]
            region = _region_lines(c, rec.get("region"))
            if region:
                lines += ["Unstated parameters:", "", *region, ""]
            quick = rec.get("quick")
            if quick is not None:
                lines += [
                    f"Quick check (`lctgames claims check {c.id} --quick`, "
                    f"{quick['runs']} runs): {quick['verdict']}.",
                    "",
                ]
    return "\n".join(lines).rstrip() + "\n"
