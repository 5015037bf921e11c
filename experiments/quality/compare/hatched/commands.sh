# stylize st
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.stylize method=st input=/work/main/outputs/compare/hatched/sketches output=/work/main/outputs/compare/hatched/stylized/st exemplar=/work/main/outputs/compare/hatched/exemplar/styled.png progress=false ckpt=outputs/learning_curve/hatched/small-fixed/ckpts/batch004000.ckpt clean_paper=0 clean_detached=0 order=bfs
