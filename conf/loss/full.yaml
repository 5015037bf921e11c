# Paper Eq. 4: L1 + LSGAN + Gaussian shape loss (Fig. 5, "ours").
w_recon: 1.0
w_disc: 1.0
w_blur: 1.0
blur_kernel: 10   # Sec. 3.4: Gaussian kernel of size 10 ...
blur_sigma: 10.0  # ... and sigma 10
gan_mode: lsgan
