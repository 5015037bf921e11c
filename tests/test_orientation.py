"""style.orientation: page-fixed ornaments are mined without rotations (but the half turn)."""

from __future__ import annotations

import numpy as np
import pytest
from omegaconf import OmegaConf

from sketchpatch.data.mining import MiningConfig, mine_patches, rotations
from sketchpatch.data.procedural import paired_exemplar
from sketchpatch.data.style_source import StyleSource
from sketchpatch.training.orientation import augmentation_for, measured_orientation
from sketchpatch.training.trainer import fit_augmentation_to_style


def test_relative_keeps_the_given_augmentation_and_fixed_keeps_only_the_half_turn():
    assert augmentation_for("relative", 15.0, True) == (15.0, True)
    assert augmentation_for("fixed", 15.0, True) == (180.0, False)
    assert rotations(augmentation_for("fixed", 8.0, True)[0]).tolist() == [0.0, 180.0]
    with pytest.raises(ValueError, match="style.orientation must be one of"):
        augmentation_for("sideways", 8.0, True)


def test_half_turn_maps_diagonal_hatching_onto_itself_and_other_rotations_do_not():
    yy, xx = np.mgrid[:96, :96]
    hatch = (((yy + xx) % 8) < 2).astype(np.float32)[None]  # 45-degree lines
    cfg = MiningConfig(patch_size=32, stride=16, rotation_step=90.0, ink_min=0.0, ink_max=1.0)
    patches = mine_patches([hatch, hatch], cfg).astype(np.float32) / 255
    per_angle = np.array_split(patches[:, 0, 0], 4)  # angles 0, 90, 180, 270

    def diagonal(block: np.ndarray) -> float:  # +1: lines along y + x = c, -1: the other way
        gy, gx = np.gradient(block, axis=(1, 2))
        return float(2 * (gx * gy).sum() / (gx**2 + gy**2).sum())

    assert diagonal(per_angle[0]) > 0.9 and diagonal(per_angle[2]) > 0.9  # the half turn
    assert diagonal(per_angle[1]) < -0.9 and diagonal(per_angle[3]) < -0.9  # crossing lines


def test_training_config_follows_the_style_orientation(caplog):
    cfg = OmegaConf.create(
        {
            "style": {"orientation": "fixed"},
            "data": {"mining": {"rotation_step": 15.0}, "hybrid": {"flip": True}},
        }
    )
    with caplog.at_level("INFO"):
        fit_augmentation_to_style(cfg)
    assert cfg.data.mining.rotation_step == 180.0 and cfg.data.hybrid.flip is False
    assert "style.orientation=fixed" in caplog.text
    cfg.style.orientation = "relative"
    cfg.data.mining.rotation_step, cfg.data.hybrid.flip = 8.0, True
    fit_augmentation_to_style(cfg)
    assert cfg.data.mining.rotation_step == 8.0 and cfg.data.hybrid.flip is True


@pytest.mark.parametrize(
    ("style", "expected"),
    [("hatched", "fixed"), ("double", "relative"), ("beads", "relative")],
)
def test_auto_measures_the_orientation_on_the_exemplar_pair(style, expected, caplog):
    styled, plain = paired_exemplar(style, 256, 6.0, 0)
    source = StyleSource(style, [styled], [plain], aligned=True)
    assert measured_orientation(source)[0] == expected
    cfg = OmegaConf.create(
        {
            "style": {"orientation": "auto"},
            "data": {"mining": {"rotation_step": 15.0}, "hybrid": {"flip": True}},
        }
    )
    with caplog.at_level("INFO"):
        fit_augmentation_to_style(cfg, source)
    assert f"style.orientation=auto: {expected}" in caplog.text
    assert cfg.data.mining.rotation_step == (180.0 if expected == "fixed" else 15.0)
    # unpaired: nothing to measure against, the paper's case
    assert measured_orientation(StyleSource(style, [styled]))[0] == "relative"
