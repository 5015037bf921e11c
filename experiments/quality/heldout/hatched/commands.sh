# stylize st
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.stylize method=st input=/work/main/outputs/heldout/test/hatched/sketches output=/work/main/outputs/heldout/test/hatched/stylized/st exemplar=/work/main/outputs/heldout/test/hatched/exemplar/styled.png progress=false ckpt=/work/main/src/sketchpatch/assets/checkpoints/hatched.ckpt clean_paper=0 clean_detached=0 order=bfs

# stylize st_recipe
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.stylize method=st input=/work/main/outputs/heldout/test/hatched/sketches output=/work/main/outputs/heldout/test/hatched/stylized/st_recipe exemplar=/work/main/outputs/heldout/test/hatched/exemplar/styled.png progress=false ckpt=/work/main/outputs/heldout/test/hatched/train/st/checkpoints/last.ckpt clean_paper=0 clean_detached=0 order=bfs
