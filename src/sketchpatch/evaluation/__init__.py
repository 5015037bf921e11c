"""Weight-free quality metrics of stylized sketches and reports on stylization runs."""

from sketchpatch.evaluation.contact_sheet import contact_sheet
from sketchpatch.evaluation.metrics import (
    content_preservation,
    ground_truth_similarity,
    orientation_consistency,
    score_all,
    seam_visibility,
    stroke_width,
    style_distance,
)
from sketchpatch.evaluation.report import evaluate_run, load_run, read_ink_as_is, score_run
from sketchpatch.evaluation.tables import write_json, write_markdown_table

__all__ = [
    "contact_sheet",
    "content_preservation",
    "evaluate_run",
    "ground_truth_similarity",
    "load_run",
    "orientation_consistency",
    "read_ink_as_is",
    "score_all",
    "score_run",
    "seam_visibility",
    "stroke_width",
    "style_distance",
    "write_json",
    "write_markdown_table",
]
