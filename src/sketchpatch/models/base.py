"""What the ST GAN and the patch CycleGAN share: manual optimisation with an lr schedule in
epochs or steps, channels-last layout and optional ``torch.compile`` of the networks."""

from __future__ import annotations

import logging
from collections.abc import Iterator

import lightning as L
import torch
from torch import nn

logger = logging.getLogger(__name__)


class PatchGANModule(L.LightningModule):
    """Base of the patch GAN modules; subclasses set ``hparams.schedule``,
    ``hparams.channels_last`` and ``hparams.compile`` and list their networks in
    :meth:`networks`.

    * schedulers step once per epoch (``schedule.unit = "epoch"``) or once per batch
      (``"step"``, call :meth:`step_schedulers_if_per_step` at the end of a training step);
    * ``channels_last`` moves every weight to channels-last layout at fit start (faster
      convolutions, slower instance norms: on the CPUs measured NCHW trains faster);
    * ``compile`` compiles each network in place (``nn.Module.compile``: the state dict keys
      stay the same) at fit start. The first steps then take a minute or two longer while
      the kernels are built; later steps run faster, most of all under bf16 autocast.
    """

    def networks(self) -> Iterator[nn.Module]:
        """The trained networks (generators and discriminators)."""
        raise NotImplementedError

    def _step_schedulers(self) -> None:
        schedulers = self.lr_schedulers()
        for s in schedulers if isinstance(schedulers, list) else [schedulers]:
            s.step()

    def step_schedulers_if_per_step(self) -> None:
        """Advance the lr schedule by one batch when it counts steps."""
        if self.hparams.schedule.get("unit", "epoch") == "step":
            self._step_schedulers()

    def on_train_epoch_end(self) -> None:
        if self.hparams.schedule.get("unit", "epoch") == "epoch":
            self._step_schedulers()

    def on_fit_start(self) -> None:
        if self.hparams.get("channels_last", False):
            self.to(memory_format=torch.channels_last)
        if self.hparams.get("compile", False):
            logger.info("compiling the networks (torch.compile): the first steps are slow")
            for net in self.networks():
                net.compile()
