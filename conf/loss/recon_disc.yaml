# Ablation (Fig. 5b): L1 + LSGAN adversarial loss (Eq. 3).
defaults:
  - full
  - _self_

w_blur: 0.0
