"""Patch CycleGAN that pairs unpaired exemplars (paper Sec. 3.6; Zhu et al. 2017).

Domain A = styled patches, domain B = plain patches. ``g_ab`` maps styled -> plain (used to
give every styled patch its plain counterpart), ``g_ba`` maps plain -> styled (the PBCG
baseline's generator); ``d_a`` judges styled patches, ``d_b`` plain ones. Objective of the
generators (LSGAN)::

    (D_b(G_ab(a)) - 1)^2 + (D_a(G_ba(b)) - 1)^2
    + lambda_a |G_ba(G_ab(a)) - a| + lambda_b |G_ab(G_ba(b)) - b|
    + lambda_identity * (lambda_a |G_ba(a) - a| + lambda_b |G_ab(b) - b|)

and of each discriminator the mean of its real and (pooled, detached) fake terms.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator
from typing import Any

import torch
import torch.nn.functional as F
from torch import nn

from sketchpatch.imaging.ink import to_net
from sketchpatch.models.base import PatchGANModule
from sketchpatch.models.checkpoint import CHECKPOINT_VERSION
from sketchpatch.models.image_pool import ImagePool
from sketchpatch.models.logging_utils import log_image_rows
from sketchpatch.models.optim import make_adam
from sketchpatch.models.schedule import linear_decay_scheduler
from sketchpatch.nn import GANLoss, NLayerDiscriminator, ResnetGenerator


class PatchCycleGAN(PatchGANModule):
    """CycleGAN on 64 px patches, manual optimisation: one Adam step of both generators, then
    one Adam step of both discriminators per batch.

    Args:
        generator: ``ResnetGenerator`` kwargs shared by ``g_ab`` and ``g_ba`` (CycleGAN:
            ngf 64, n_blocks 9, instance norm).
        discriminator: ``NLayerDiscriminator`` kwargs of ``d_a`` and ``d_b`` (ndf 64,
            n_layers 3).
        loss: ``lambda_a`` and ``lambda_b`` (cycle weights, 10), ``lambda_identity`` (0.5, a
            fraction of the cycle weight as in CycleGAN; 0 switches identity off) and
            ``gan_mode`` ("lsgan").
        optim: ``lr`` (2e-4), ``beta1`` (0.5), ``beta2`` (0.999).
        schedule: ``n_constant``, ``n_decay`` (paper recipe: 50 + 50 epochs) and ``unit``.
        pool_size: fake-image history per discriminator (50; 0 = none).
        patch_size, channels: patch geometry (stored for the stylization step).
        exemplar_stroke_width: stroke width of the plain domain (px).
        style: style name, for the record.
        log_images_every_n_steps: TensorBoard grid period in batches (0: never).
        channels_last: channels-last memory format (off by default: NCHW trains faster on
            CPU, see ``experiments/speed/bench_train``).
        compile: ``torch.compile`` the networks at fit start (see :class:`PatchGANModule`).
        seed: seed of the image pools.

    Batches: ``{"real_a": (N, C, p, p) uint8 styled, "real_b": (N, C, p, p) uint8 plain}``,
    ink = 255 (see :class:`sketchpatch.data.datamodule.UnpairedPatchDataModule`).
    """

    def __init__(
        self,
        generator: dict[str, Any],
        discriminator: dict[str, Any],
        loss: dict[str, Any],
        optim: dict[str, Any],
        schedule: dict[str, Any],
        pool_size: int = 50,
        patch_size: int = 64,
        channels: int = 1,
        exemplar_stroke_width: float = 0.0,
        style: str = "",
        log_images_every_n_steps: int = 200,
        channels_last: bool = False,
        compile: bool = False,
        seed: int = 0,
    ) -> None:
        super().__init__()
        self.save_hyperparameters()
        self.automatic_optimization = False
        gen_kwargs = {**generator, "in_channels": channels, "out_channels": channels}
        self.hparams.generator = gen_kwargs
        self.g_ab = ResnetGenerator(**gen_kwargs)
        self.g_ba = ResnetGenerator(**gen_kwargs)
        self.d_a = NLayerDiscriminator(in_channels=channels, **discriminator)
        self.d_b = NLayerDiscriminator(in_channels=channels, **discriminator)
        self.gan_loss = GANLoss(loss.get("gan_mode", "lsgan"))
        self.pool_a = ImagePool(pool_size, seed=seed)
        self.pool_b = ImagePool(pool_size, seed=seed + 1)

    def networks(self) -> Iterator[nn.Module]:
        yield from (self.g_ab, self.g_ba, self.d_a, self.d_b)

    def forward(self, plain: torch.Tensor) -> torch.Tensor:
        """``(N, C, p, p)`` plain patch in [-1, 1] -> styled patch (``g_ba``, ink = +1)."""
        return self.g_ba(plain)

    def to_plain(self, styled: torch.Tensor) -> torch.Tensor:
        """``(N, C, p, p)`` styled patch in [-1, 1] -> plain counterpart (``g_ab``, ink = +1)."""
        return self.g_ab(styled)

    # -- losses -----------------------------------------------------------------------------
    def generator_losses(
        self, real_a: torch.Tensor, real_b: torch.Tensor
    ) -> tuple[dict[str, torch.Tensor], dict[str, torch.Tensor]]:
        """Weighted loss terms of both generators and the images they produced.

        Returns:
            ``(terms, images)``: terms ``gan_ab``, ``gan_ba``, ``cycle_a``, ``cycle_b`` and,
            when identity is on, ``idt_a``, ``idt_b``; images ``fake_b``, ``rec_a``,
            ``fake_a``, ``rec_b`` in [-1, 1].
        """
        w = self.hparams.loss
        lam_a, lam_b = float(w.get("lambda_a", 10.0)), float(w.get("lambda_b", 10.0))
        lam_idt = float(w.get("lambda_identity", 0.5))
        fake_b = self.g_ab(real_a)
        rec_a = self.g_ba(fake_b)
        fake_a = self.g_ba(real_b)
        rec_b = self.g_ab(fake_a)
        terms = {
            "gan_ab": self.gan_loss(self.d_b(fake_b), True),
            "gan_ba": self.gan_loss(self.d_a(fake_a), True),
            "cycle_a": lam_a * F.l1_loss(rec_a.float(), real_a.float()),
            "cycle_b": lam_b * F.l1_loss(rec_b.float(), real_b.float()),
        }
        if lam_idt > 0:
            terms["idt_a"] = lam_a * lam_idt * F.l1_loss(self.g_ba(real_a).float(), real_a.float())
            terms["idt_b"] = lam_b * lam_idt * F.l1_loss(self.g_ab(real_b).float(), real_b.float())
        images = {"fake_b": fake_b, "rec_a": rec_a, "fake_a": fake_a, "rec_b": rec_b}
        return terms, images

    def discriminator_losses(
        self,
        real_a: torch.Tensor,
        real_b: torch.Tensor,
        fake_a: torch.Tensor,
        fake_b: torch.Tensor,
    ) -> dict[str, torch.Tensor]:
        """LSGAN losses ``d_a`` and ``d_b``: mean of real and pooled (detached) fake terms."""
        pooled_a = self.pool_a.query(fake_a)
        pooled_b = self.pool_b.query(fake_b)
        return {
            "d_a": 0.5
            * (self.gan_loss(self.d_a(real_a), True) + self.gan_loss(self.d_a(pooled_a), False)),
            "d_b": 0.5
            * (self.gan_loss(self.d_b(real_b), True) + self.gan_loss(self.d_b(pooled_b), False)),
        }

    # -- training ---------------------------------------------------------------------------
    def _inputs(self, batch: dict[str, torch.Tensor]) -> tuple[torch.Tensor, torch.Tensor]:
        fmt = torch.channels_last if self.hparams.channels_last else torch.contiguous_format
        a, b = (to_net(batch[k]).contiguous(memory_format=fmt) for k in ("real_a", "real_b"))
        return a, b

    def training_step(self, batch: dict[str, torch.Tensor], batch_idx: int) -> None:
        real_a, real_b = self._inputs(batch)
        opt_g, opt_d = self.optimizers()

        with self.toggled_optimizer(opt_g):
            terms, images = self.generator_losses(real_a, real_b)
            loss_g = sum(terms.values())
            opt_g.zero_grad(set_to_none=True)
            self.manual_backward(loss_g)
            opt_g.step()

        with self.toggled_optimizer(opt_d):
            d_terms = self.discriminator_losses(
                real_a, real_b, images["fake_a"].detach(), images["fake_b"].detach()
            )
            loss_d = d_terms["d_a"] + d_terms["d_b"]
            opt_d.zero_grad(set_to_none=True)
            self.manual_backward(loss_d)
            opt_d.step()

        self.step_schedulers_if_per_step()
        logs = {f"loss/g_{k}": v.detach() for k, v in terms.items()}
        logs["loss/g_total"] = loss_g.detach()
        logs.update({f"loss/{k}": v.detach() for k, v in d_terms.items()})
        logs["lr"] = torch.tensor(opt_g.param_groups[0]["lr"])
        self.log_dict(logs, prog_bar=False, on_step=True, on_epoch=False)
        self.log("g", loss_g.detach(), prog_bar=True, on_step=True, on_epoch=False, logger=False)
        self.log("d", loss_d.detach(), prog_bar=True, on_step=True, on_epoch=False, logger=False)

        every = int(self.hparams.log_images_every_n_steps)
        if every > 0 and batch_idx % every == 0:
            log_image_rows(
                self,
                "cyclegan/real_A|fake_B|rec_A|real_B|fake_A|rec_B",
                [
                    real_a,
                    images["fake_b"],
                    images["rec_a"],
                    real_b,
                    images["fake_a"],
                    images["rec_b"],
                ],
            )

    def configure_optimizers(self) -> Any:
        o, s = self.hparams.optim, self.hparams.schedule
        opt_g = make_adam(itertools.chain(self.g_ab.parameters(), self.g_ba.parameters()), o)
        opt_d = make_adam(itertools.chain(self.d_a.parameters(), self.d_b.parameters()), o)
        scheds = [
            linear_decay_scheduler(opt, int(s["n_constant"]), int(s["n_decay"]))
            for opt in (opt_g, opt_d)
        ]
        return [opt_g, opt_d], scheds

    # -- checkpoint metadata ----------------------------------------------------------------
    def on_save_checkpoint(self, checkpoint: dict[str, Any]) -> None:
        checkpoint["sketchpatch"] = {
            "kind": "cyclegan",
            "version": CHECKPOINT_VERSION,
            "patch_size": int(self.hparams.patch_size),
            "channels": int(self.hparams.channels),
            "generator": dict(self.hparams.generator),
            "exemplar_stroke_width": float(self.hparams.exemplar_stroke_width),
            "style": str(self.hparams.style),
        }
        checkpoint["image_pools"] = {"a": self.pool_a.state_dict(), "b": self.pool_b.state_dict()}

    def on_load_checkpoint(self, checkpoint: dict[str, Any]) -> None:
        pools = checkpoint.get("image_pools")
        if pools:
            self.pool_a.load_state_dict(pools["a"])
            self.pool_b.load_state_dict(pools["b"])
