# Ablation (Fig. 5a): reconstruction L1 only; no discriminator is built or stepped.
w_recon: 1.0
w_disc: 0.0
w_blur: 0.0
blur_kernel: 10
blur_sigma: 10.0
gan_mode: lsgan
