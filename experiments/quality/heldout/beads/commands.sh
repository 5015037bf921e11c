# train st_recipe_clean
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.train style=beads style.size=384 style.stroke_width=6.0 experiment=demo seed=0 data.mining.rotation_step=15.0 data.mining.stride=12 trainer.precision=32-true trainer.enable_progress_bar=false paths.cache_dir=/work/main/outputs/heldout/test/beads/cache model.generator.ngf=16 model.generator.n_blocks=3 model.discriminator.ndf=16 model.schedule.unit=step model.schedule.n_constant=600 model.schedule.n_decay=200 data.batch_size=32 trainer.max_steps=1600 preview.enabled=false net.generator.reach=auto hydra.run.dir=/work/main/outputs/heldout/test/beads/train/st_clean

# stylize st_recipe_clean
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.stylize method=st input=/work/main/outputs/heldout/test/beads/sketches output=/work/main/outputs/heldout/test/beads/stylized/st_recipe_clean exemplar=/work/main/outputs/heldout/test/beads/exemplar/styled.png progress=false ckpt=/work/main/outputs/heldout/test/beads/train/st_clean/checkpoints/last.ckpt clean_paper=0 clean_detached=0 order=bfs

# 2026-12-18, commit 338bea5 (with uncommitted changes): python -m experiments.quality.heldout.run --style beads --reuse --methods st st_recipe st_recipe_clean pix2pix pbcg image_analogies gpdm
# stylize st
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.stylize method=st input=/work/main/outputs/heldout/test/beads/sketches output=/work/main/outputs/heldout/test/beads/stylized/st exemplar=/work/main/outputs/heldout/test/beads/exemplar/styled.png progress=false ckpt=/work/main/src/sketchpatch/assets/checkpoints/beads.ckpt clean_paper=0 clean_detached=0 order=bfs

# 2026-12-18, commit fe2e5bbd8641edc2dec597d71a3271a44d959b75 (with uncommitted changes): python -m experiments.quality.heldout.run --style beads --reuse --methods st st_recipe st_recipe_clean pix2pix pbcg image_analogies gpdm
# stylize st
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.stylize method=st input=/work/main/outputs/heldout/test/beads/sketches output=/work/main/outputs/heldout/test/beads/stylized/st exemplar=/work/main/outputs/heldout/test/beads/exemplar/styled.png progress=false ckpt=/work/main/src/sketchpatch/assets/checkpoints/beads.ckpt clean_paper=0 clean_detached=0 order=bfs

# stylize st_recipe
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.stylize method=st input=/work/main/outputs/heldout/test/beads/sketches output=/work/main/outputs/heldout/test/beads/stylized/st_recipe exemplar=/work/main/outputs/heldout/test/beads/exemplar/styled.png progress=false ckpt=/work/main/outputs/heldout/test/beads/train/st/checkpoints/last.ckpt clean_paper=0 clean_detached=0 order=bfs

# stylize st_recipe_clean
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.stylize method=st input=/work/main/outputs/heldout/test/beads/sketches output=/work/main/outputs/heldout/test/beads/stylized/st_recipe_clean exemplar=/work/main/outputs/heldout/test/beads/exemplar/styled.png progress=false ckpt=/work/main/outputs/heldout/test/beads/train/st_clean/checkpoints/last.ckpt clean_paper=0 clean_detached=0 order=bfs

# 2026-12-18, commit b2aae56aa75bc977af753dea69d8a38f898ede84 (with uncommitted changes): python -m experiments.quality.heldout.run --style beads --reuse --methods st st_recipe st_recipe_clean pix2pix pbcg image_analogies gpdm
# stylize st
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.stylize method=st input=/work/main/outputs/heldout/test/beads/sketches output=/work/main/outputs/heldout/test/beads/stylized/st exemplar=/work/main/outputs/heldout/test/beads/exemplar/styled.png progress=false ckpt=/work/main/src/sketchpatch/assets/checkpoints/beads.ckpt clean_paper=0 clean_detached=0 order=bfs

# stylize st_recipe
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.stylize method=st input=/work/main/outputs/heldout/test/beads/sketches output=/work/main/outputs/heldout/test/beads/stylized/st_recipe exemplar=/work/main/outputs/heldout/test/beads/exemplar/styled.png progress=false ckpt=/work/main/outputs/heldout/test/beads/train/st/checkpoints/last.ckpt clean_paper=0 clean_detached=0 order=bfs

# stylize st_recipe_clean
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.stylize method=st input=/work/main/outputs/heldout/test/beads/sketches output=/work/main/outputs/heldout/test/beads/stylized/st_recipe_clean exemplar=/work/main/outputs/heldout/test/beads/exemplar/styled.png progress=false ckpt=/work/main/outputs/heldout/test/beads/train/st_clean/checkpoints/last.ckpt clean_paper=0 clean_detached=0 order=bfs

# 2026-12-18, commit aca21a94aa41e49a74f85cd08ab573c3f0fd5d6e (with uncommitted changes): python -m experiments.quality.heldout.run --style beads --reuse --methods st st_recipe st_recipe_clean pix2pix pbcg image_analogies gpdm
# stylize st
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.stylize method=st input=/work/main/outputs/heldout/test/beads/sketches output=/work/main/outputs/heldout/test/beads/stylized/st exemplar=/work/main/outputs/heldout/test/beads/exemplar/styled.png progress=false ckpt=/work/main/src/sketchpatch/assets/checkpoints/beads.ckpt clean_paper=0 clean_detached=0 order=bfs

# stylize st_recipe
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.stylize method=st input=/work/main/outputs/heldout/test/beads/sketches output=/work/main/outputs/heldout/test/beads/stylized/st_recipe exemplar=/work/main/outputs/heldout/test/beads/exemplar/styled.png progress=false ckpt=/work/main/outputs/heldout/test/beads/train/st/checkpoints/last.ckpt clean_paper=0 clean_detached=0 order=bfs

# stylize st_recipe_clean
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.stylize method=st input=/work/main/outputs/heldout/test/beads/sketches output=/work/main/outputs/heldout/test/beads/stylized/st_recipe_clean exemplar=/work/main/outputs/heldout/test/beads/exemplar/styled.png progress=false ckpt=/work/main/outputs/heldout/test/beads/train/st_clean/checkpoints/last.ckpt clean_paper=0 clean_detached=0 order=bfs
