# stylize st
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.stylize method=st input=/work/main/outputs/compare/barbed/sketches output=/work/main/outputs/compare/barbed/stylized/st exemplar=/work/main/outputs/compare/barbed/exemplar/styled.png progress=false ckpt=outputs/learning_curve/barbed/medium-decay/ckpts/batch005000.ckpt clean_paper=0 clean_detached=0 order=bfs
