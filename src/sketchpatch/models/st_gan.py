"""Seamless-translation (ST) GAN: the paper's main network (Sec. 3.2-3.4, Fig. 2).

The generator G maps a hybrid patch h (plain inside, styled borders) to the fully styled
patch s. Its loss is ``w_recon * L1(G(h), s) + w_disc * (D(G(h)) - 1)^2
+ w_blur * L1(g(G(h)), g(s))`` with g a Gaussian filter; the PatchGAN D sees G(h) as fake
and a randomly drawn styled patch as real (LSGAN). Loss sets switch terms off for the
ablation (Fig. 5); without ``w_disc`` there is no discriminator at all.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import torch
import torch.nn.functional as F
from torch import nn

from sketchpatch.imaging.ink import to_net
from sketchpatch.models.base import PatchGANModule
from sketchpatch.models.checkpoint import CHECKPOINT_VERSION
from sketchpatch.models.ema import ema_decay, ema_update, make_shadow
from sketchpatch.models.logging_utils import log_image_rows
from sketchpatch.models.optim import make_adam
from sketchpatch.models.schedule import linear_decay_scheduler
from sketchpatch.nn import GANLoss, GaussianBlur, NLayerDiscriminator, ResnetGenerator


class SeamlessTranslationGAN(PatchGANModule):
    """ST generator (+ optional PatchGAN) trained with manual optimisation: G step, then D step.

    Args:
        generator: ``ResnetGenerator`` kwargs (paper: ngf 64, n_blocks 9, instance norm).
        discriminator: ``NLayerDiscriminator`` kwargs (paper: ndf 64, n_layers 3).
        loss: ``w_recon``, ``w_disc``, ``w_blur`` (paper: all 1), ``blur_kernel`` (10),
            ``blur_sigma`` (10), ``gan_mode`` ("lsgan").
        optim: ``lr`` (2e-4), ``beta1`` (0.5), ``beta2`` (0.999).
        schedule: ``n_constant``, ``n_decay`` and ``unit`` ("epoch" or "step").
        patch_size, channels: patch geometry (stored in the checkpoint for inference).
        exemplar_stroke_width: median stroke width of the plain training domain (px).
        style: style name, for the record.
        style_info: primitives describing the style (kind, pattern) for ground truth.
        log_images_every_n_steps: TensorBoard grid period in batches (0: never).
        channels_last: run convolutions in channels-last memory format (off by default:
            NCHW trains faster on CPU, see ``experiments/speed/bench_train``).
        compile: ``torch.compile`` the networks at fit start (see :class:`PatchGANModule`).
        self_strips: share of the training hybrids whose styled border is the generator's
            own output for the plain patch (detached) instead of the true style, as at
            inference, where the strips are the network's earlier outputs (scheduled
            sampling); 0 (default): always the true style.
        ema: decay of an exponential moving average of the generator's weights
            (:mod:`sketchpatch.models.ema`), e.g. 0.999; 0 (default): none. With it, a saved
            checkpoint holds the average under ``generator.`` (what stylization loads) and
            the last iterate under ``generator_raw.``; resuming swaps them back.
        context: px of ring around the window in each training patch (``data.hybrid.
            context``): the generator translates the whole crop, every loss sees the
            ``patch_size`` window at its centre only, as stylization with ``grid.context``
            keeps only the window; 0 (default): the patch is the window.
    """

    def __init__(
        self,
        generator: dict[str, Any],
        discriminator: dict[str, Any],
        loss: dict[str, Any],
        optim: dict[str, Any],
        schedule: dict[str, Any],
        patch_size: int = 64,
        channels: int = 1,
        exemplar_stroke_width: float = 0.0,
        style: str = "",
        style_info: dict[str, Any] | None = None,
        log_images_every_n_steps: int = 200,
        channels_last: bool = False,
        compile: bool = False,
        self_strips: float = 0.0,
        ema: float = 0.0,
        context: int = 0,
    ) -> None:
        super().__init__()
        self.save_hyperparameters()
        self.automatic_optimization = False
        gen_kwargs = {**generator, "in_channels": channels, "out_channels": channels}
        self.hparams.generator = gen_kwargs
        self.generator = ResnetGenerator(**gen_kwargs)
        self.use_disc = float(loss.get("w_disc", 0.0)) > 0
        self.use_blur = float(loss.get("w_blur", 0.0)) > 0
        self.discriminator = (
            NLayerDiscriminator(in_channels=channels, **discriminator) if self.use_disc else None
        )
        self.generator_ema = make_shadow(self.generator) if float(ema) > 0 else None
        self.gan_loss = GANLoss(loss.get("gan_mode", "lsgan"))
        self.blur = GaussianBlur(
            channels, int(loss.get("blur_kernel", 10)), float(loss.get("blur_sigma", 10.0))
        )
        # a styled exemplar patch (uint8, ink = 255) for orientation seeding at inference
        self.register_buffer(
            "seed_patch", torch.zeros(channels, patch_size, patch_size, dtype=torch.uint8)
        )

    def networks(self) -> Iterator[nn.Module]:
        yield self.generator
        if self.discriminator is not None:
            yield self.discriminator

    def forward(self, hybrid: torch.Tensor) -> torch.Tensor:
        """``(N, C, p, p)`` hybrid in [-1, 1] -> styled patch in [-1, 1] (ink = +1)."""
        return self.generator(hybrid)

    # -- training ---------------------------------------------------------------------------
    def _inputs(self, batch: dict[str, torch.Tensor]) -> dict[str, torch.Tensor]:
        fmt = torch.channels_last if self.hparams.channels_last else torch.contiguous_format
        return {k: to_net(v).contiguous(memory_format=fmt) for k, v in batch.items()}

    def own_strip_hybrids(
        self, hybrid: torch.Tensor, plain: torch.Tensor, border: torch.Tensor
    ) -> torch.Tensor:
        """The hybrids ``(N, C, p, p)`` in [-1, 1], a ``self_strips`` share of them with the
        generator's own (detached) output for the ``plain`` patch where ``border`` (bool,
        ``(N, 1, p, p)``: the styled border) is set. Which hybrids is drawn from torch's
        generator (seeded by the run's seed)."""
        share = float(self.hparams.get("self_strips", 0.0))
        if share <= 0.0:
            return hybrid
        with torch.no_grad():
            own = self.generator(plain).to(hybrid.dtype)
        pick = torch.rand(hybrid.shape[0], 1, 1, 1, device=hybrid.device) < share
        return torch.where(pick & border, own, hybrid)

    def window(self, x: torch.Tensor) -> torch.Tensor:
        """The ``patch_size`` window at the centre of ``(N, C, p + 2 context, ...)``."""
        m = int(self.hparams.get("context", 0))
        return x[..., m : x.shape[-2] - m, m : x.shape[-1] - m] if m else x

    def generator_losses(
        self, fake: torch.Tensor, styled: torch.Tensor
    ) -> dict[str, torch.Tensor]:
        """Weighted loss terms of G for ``fake = G(h)`` against the styled target."""
        w = self.hparams.loss
        terms = {"recon": float(w.get("w_recon", 1.0)) * F.l1_loss(fake.float(), styled.float())}
        if self.use_blur:
            terms["blur"] = float(w["w_blur"]) * F.l1_loss(
                self.blur(fake.float()), self.blur(styled.float())
            )
        if self.use_disc:
            terms["disc"] = float(w["w_disc"]) * self.gan_loss(self.discriminator(fake), True)
        return terms

    def discriminator_loss(self, real: torch.Tensor, fake: torch.Tensor) -> torch.Tensor:
        """LSGAN D loss: mean of the real and (detached) fake terms."""
        return 0.5 * (
            self.gan_loss(self.discriminator(real), True)
            + self.gan_loss(self.discriminator(fake.detach()), False)
        )

    def training_step(self, batch: dict[str, torch.Tensor], batch_idx: int) -> None:
        x = self._inputs(batch)
        optimizers = self.optimizers()
        opt_g = optimizers[0] if isinstance(optimizers, list) else optimizers

        with self.toggled_optimizer(opt_g):
            hybrid = self.own_strip_hybrids(x["hybrid"], x["plain"], batch["mask"] > 0)
            fake = self.window(self.generator(hybrid))
            terms = self.generator_losses(fake, self.window(x["styled"]))
            loss_g = sum(terms.values())
            opt_g.zero_grad(set_to_none=True)
            self.manual_backward(loss_g)
            opt_g.step()
        if self.generator_ema is not None:
            decay = ema_decay(self.global_step // (2 if self.use_disc else 1), self.hparams.ema)
            ema_update(self.generator_ema, self.generator, decay)
        logs = {f"loss/g_{k}": v.detach() for k, v in terms.items()}
        logs["loss/g_total"] = loss_g.detach()

        if self.use_disc:
            opt_d = optimizers[1]
            with self.toggled_optimizer(opt_d):
                loss_d = self.discriminator_loss(self.window(x["real"]), fake)
                opt_d.zero_grad(set_to_none=True)
                self.manual_backward(loss_d)
                opt_d.step()
            logs["loss/d"] = loss_d.detach()

        self.step_schedulers_if_per_step()
        logs["lr"] = torch.tensor(opt_g.param_groups[0]["lr"])
        self.log_dict(logs, prog_bar=False, on_step=True, on_epoch=False)
        self.log("g", loss_g.detach(), prog_bar=True, on_step=True, on_epoch=False, logger=False)

        every = int(self.hparams.log_images_every_n_steps)
        if every > 0 and batch_idx % every == 0:
            log_image_rows(
                self,
                "train/hybrid|generated|styled|mask",
                [self.window(hybrid), fake, self.window(x["styled"]), self.window(x["mask"])],
            )

    def configure_optimizers(self) -> Any:
        o, s = self.hparams.optim, self.hparams.schedule
        opts = [make_adam(self.generator.parameters(), o)]
        if self.use_disc:
            opts.append(make_adam(self.discriminator.parameters(), o))
        scheds = [
            linear_decay_scheduler(opt, int(s["n_constant"]), int(s["n_decay"])) for opt in opts
        ]
        return opts, scheds

    # -- checkpoint metadata ----------------------------------------------------------------
    def on_save_checkpoint(self, checkpoint: dict[str, Any]) -> None:
        checkpoint["sketchpatch"] = {
            "kind": "st",
            "version": CHECKPOINT_VERSION,
            "patch_size": int(self.hparams.patch_size),
            "channels": int(self.hparams.channels),
            "generator": dict(self.hparams.generator),
            "exemplar_stroke_width": float(self.hparams.exemplar_stroke_width),
            "style": str(self.hparams.style),
            "style_info": dict(self.hparams.style_info or {}),
        }
        if self.generator_ema is not None:
            checkpoint["sketchpatch"]["ema"] = float(self.hparams.ema)
            swap_prefixes(
                checkpoint["state_dict"], "generator_ema.", "generator.", "generator_raw."
            )

    def on_load_checkpoint(self, checkpoint: dict[str, Any]) -> None:
        if checkpoint.get("sketchpatch", {}).get("ema"):  # as trained: raw back under generator.
            swap_prefixes(
                checkpoint["state_dict"], "generator_raw.", "generator.", "generator_ema."
            )


def swap_prefixes(state: dict[str, Any], incoming: str, slot: str, outgoing: str) -> None:
    """In place: the weights under ``slot`` move to ``outgoing`` and those under ``incoming``
    take their place under ``slot`` (e.g. the EMA generator becomes ``generator.``)."""
    moved = {
        outgoing + k[len(slot) :]: state.pop(k) for k in [k for k in state if k.startswith(slot)]
    }
    state.update(
        {
            slot + k[len(incoming) :]: state.pop(k)
            for k in [k for k in state if k.startswith(incoming)]
        }
    )
    state.update(moved)
