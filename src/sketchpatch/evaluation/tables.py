"""A run's scores as files: strict JSON and a Markdown table with a legend."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

# How to read each metric, shown under the Markdown table.
METRIC_NOTES: dict[str, str] = {
    "seam_visibility": "step strength on patch seams / elsewhere; 1 = no visible seams",
    "seam_peak": "worst grid phase's step over the median phase, wherever the cut runs; "
    "about 1-1.3 seamless",
    "seam_excess": "steps added over the ground truth's at the worst grid phase; <= 0 none",
    "content_coverage": "fraction of the sketch's skeleton with output ink nearby; higher",
    "content_spurious": "fraction of output ink far from every sketch stroke; lower",
    "content_score": "coverage * (1 - spurious); higher",
    "orientation_consistency": "ornament orientation relative to the stroke, in [0, 1]; higher",
    "orientation_global": "one ornament angle on the whole page, in [0, 1] (fixed-angle styles)",
    "style_distance": "sliced Wasserstein distance of ink patches to the exemplar's; lower",
    "gt_blur_l1": "L1 between Gaussian-blurred output and ground truth; lower",
    "gt_ssim": "SSIM to the ground truth; higher",
}


def finite_or_none(value: Any) -> Any:
    """``value`` with every non-finite float (inf, nan), however deeply nested in dicts,
    lists and tuples, replaced by None: what strict JSON can hold."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: finite_or_none(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [finite_or_none(v) for v in value]
    return value


def write_json(results: dict[str, Any], path: str | Path) -> None:
    """Write results as strict JSON; non-finite metric values (inf, nan) become null."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    text = json.dumps(finite_or_none(results), indent=2, allow_nan=False)
    path.write_text(text + "\n", encoding="utf-8")


def _fmt(value: float | None) -> str:
    if value is None:
        return ""
    if math.isnan(value):
        return "nan"
    if math.isinf(value):
        return "inf" if value > 0 else "-inf"
    return f"{value:.4g}"


def markdown_table(results: dict[str, Any]) -> str:
    """Results as a Markdown table: one row per item, a mean row, and a legend."""
    rows = [(item["stem"], item["metrics"]) for item in results["items"]]
    rows.append(("**mean**", results["mean"]))
    keys = list(dict.fromkeys(k for _, metrics in rows for k in metrics))
    title = f"# Evaluation of {results.get('run')}"
    about = ", ".join(
        f"{k}: {results[k]}" for k in ("style", "method", "exemplar") if results.get(k)
    )
    lines = [title, ""] + ([about, ""] if about else [])
    lines.append("| item | " + " | ".join(keys) + " |")
    lines.append("|---|" + "---:|" * len(keys))
    for name, metrics in rows:
        lines.append(f"| {name} | " + " | ".join(_fmt(metrics.get(k)) for k in keys) + " |")
    lines.append("")
    lines += [f"- `{k}`: {METRIC_NOTES[k]}" for k in keys if k in METRIC_NOTES]
    return "\n".join(lines) + "\n"


def write_markdown_table(results: dict[str, Any], path: str | Path) -> str:
    """Write :func:`markdown_table` to ``path`` and return the text."""
    text = markdown_table(results)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text, encoding="utf-8")
    return text
