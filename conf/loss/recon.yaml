# Ablation (Fig. 5a): reconstruction L1 only; no discriminator is built or stepped.
defaults:
  - full
  - _self_

w_disc: 0.0
w_blur: 0.0
