# stylize st
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.stylize method=st input=/work/main/outputs/compare/double/sketches output=/work/main/outputs/compare/double/stylized/st exemplar=/work/main/outputs/compare/double/exemplar/styled.png progress=false ckpt=outputs/learning_curve/double/medium-decay/ckpts/batch005000.ckpt clean_paper=0 clean_detached=0 order=bfs
