# Ablation (Fig. 5c): L1 + Gaussian shape loss; no discriminator.
defaults:
  - full
  - _self_

w_disc: 0.0
