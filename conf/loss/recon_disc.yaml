# Ablation (Fig. 5b): L1 + LSGAN adversarial loss (Eq. 3).
w_recon: 1.0
w_disc: 1.0
w_blur: 0.0
blur_kernel: 10
blur_sigma: 10.0
gan_mode: lsgan
