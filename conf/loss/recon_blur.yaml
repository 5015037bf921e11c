# Ablation (Fig. 5c): L1 + Gaussian shape loss; no discriminator.
w_recon: 1.0
w_disc: 0.0
w_blur: 1.0
blur_kernel: 10
blur_sigma: 10.0
gan_mode: lsgan
