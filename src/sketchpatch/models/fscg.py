"""Full-sketch CycleGAN (FSCG), the paper's second baseline (Sec. 4.2, "Baselines").

The patch CycleGAN's objective, networks and optimisation (:class:`PatchCycleGAN`) on whole
images instead of patches: styled glyphs (domain A) and plain glyphs (domain B), each rotated
in 1 degree steps (36 glyphs -> about 13k images), at one resolution (e.g. 256 px). At test
time the whole sketch is resized to that resolution, translated by ``g_ba`` (plain -> styled)
and resized back (:func:`sketchpatch.baselines.fscg.translate_whole`).
"""

from __future__ import annotations

from typing import Any

from sketchpatch.models.cyclegan import PatchCycleGAN


class FullSketchCycleGAN(PatchCycleGAN):
    """:class:`PatchCycleGAN` on ``resolution x resolution`` whole images.

    Args:
        resolution: side of the training images in px (a multiple of 4).
        fill: share of the image side that an image's ink box spans (stored for inference).
        style_info: primitives describing the style (kind, pattern) for ground truth.
        **kwargs: :class:`PatchCycleGAN` arguments (``generator``, ``discriminator``, ``loss``,
            ``optim``, ``schedule``, ``pool_size``, ``channels``, ...); ``patch_size`` is
            ``resolution``.

    Batches: ``{"real_a": (N, C, S, S) uint8 styled, "real_b": (N, C, S, S) uint8 plain}``,
    ink = 255, ``S = resolution``.
    """

    def __init__(
        self,
        generator: dict[str, Any],
        discriminator: dict[str, Any],
        loss: dict[str, Any],
        optim: dict[str, Any],
        schedule: dict[str, Any],
        resolution: int = 256,
        fill: float = 0.8,
        style_info: dict[str, Any] | None = None,
        **kwargs: Any,
    ) -> None:
        if resolution % 4:
            raise ValueError(f"resolution must be a multiple of 4, not {resolution}")
        kwargs["patch_size"] = resolution
        super().__init__(generator, discriminator, loss, optim, schedule, **kwargs)
        self.fscg_meta = {
            "resolution": int(resolution),
            "fill": float(fill),
            "style_info": dict(style_info or {}),
        }
        self.hparams.update(self.fscg_meta)

    def on_save_checkpoint(self, checkpoint: dict[str, Any]) -> None:
        """The patch CycleGAN's metadata with kind ``fscg``, resolution, fill, style info."""
        super().on_save_checkpoint(checkpoint)
        checkpoint["sketchpatch"].update(kind="fscg", **self.fscg_meta)
