# stylize st
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.stylize method=st input=/work/main/outputs/compare/beads/sketches output=/work/main/outputs/compare/beads/stylized/st exemplar=/work/main/outputs/compare/beads/exemplar/styled.png progress=false ckpt=outputs/learning_curve/beads/small/ckpts/batch001940.ckpt clean_paper=0 clean_detached=0 order=bfs
