"""Plain ``nn.Module`` building blocks: generators, discriminators and losses."""

from sketchpatch.nn.discriminators import NLayerDiscriminator
from sketchpatch.nn.generators import ResnetGenerator
from sketchpatch.nn.losses import GANLoss, GaussianBlur

__all__ = ["GANLoss", "GaussianBlur", "NLayerDiscriminator", "ResnetGenerator"]
