# stylize st
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.stylize method=st input=/work/main/outputs/heldout/test/barbed/sketches output=/work/main/outputs/heldout/test/barbed/stylized/st exemplar=/work/main/outputs/heldout/test/barbed/exemplar/styled.png progress=false ckpt=/work/main/src/sketchpatch/assets/checkpoints/barbed.ckpt clean_paper=0 clean_detached=0 order=bfs

# stylize st_recipe
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.stylize method=st input=/work/main/outputs/heldout/test/barbed/sketches output=/work/main/outputs/heldout/test/barbed/stylized/st_recipe exemplar=/work/main/outputs/heldout/test/barbed/exemplar/styled.png progress=false ckpt=/work/main/outputs/heldout/test/barbed/train/st/checkpoints/last.ckpt clean_paper=0 clean_detached=0 order=bfs
