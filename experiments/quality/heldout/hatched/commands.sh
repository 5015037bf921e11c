# train st_recipe
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.train style=hatched style.size=384 style.stroke_width=6.0 experiment=demo seed=0 data.mining.rotation_step=15.0 data.mining.stride=12 trainer.precision=32-true trainer.enable_progress_bar=false paths.cache_dir=/work/main/outputs/heldout/test/hatched/cache model.generator.ngf=16 model.generator.n_blocks=3 model.discriminator.ndf=16 model.schedule.unit=step model.schedule.n_constant=600 model.schedule.n_decay=200 data.batch_size=32 trainer.max_steps=1600 preview.enabled=false hydra.run.dir=/work/main/outputs/heldout/test/hatched/train/st

# train pix2pix
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.train style=hatched style.size=384 style.stroke_width=6.0 experiment=demo seed=0 data.mining.rotation_step=15.0 data.mining.stride=12 trainer.precision=32-true trainer.enable_progress_bar=false paths.cache_dir=/work/main/outputs/heldout/test/hatched/cache model.generator.ngf=16 model.generator.n_blocks=3 model.discriminator.ndf=16 model.schedule.unit=step model.schedule.n_constant=600 model.schedule.n_decay=200 data.batch_size=32 trainer.max_steps=1600 preview.enabled=false data.hybrid.rule=none hydra.run.dir=/work/main/outputs/heldout/test/hatched/train/pix2pix

# train pbcg
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.train_baseline baseline=pbcg style=hatched style.size=384 style.stroke_width=6.0 experiment=demo seed=0 data.mining.rotation_step=15.0 data.mining.stride=12 trainer.precision=32-true trainer.enable_progress_bar=false paths.cache_dir=/work/main/outputs/heldout/test/hatched/cache pairing.model.generator.ngf=16 pairing.model.generator.n_blocks=3 pairing.model.discriminator.ndf=16 pairing.model.schedule.unit=step pairing.model.schedule.n_constant=300 pairing.model.schedule.n_decay=100 pairing.batch_size=16 ++pairing.trainer.max_steps=800 pairing.trainer.max_epochs=1000 hydra.run.dir=/work/main/outputs/heldout/test/hatched/train/pbcg

# stylize st
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.stylize method=st input=/work/main/outputs/heldout/test/hatched/sketches output=/work/main/outputs/heldout/test/hatched/stylized/st exemplar=/work/main/outputs/heldout/test/hatched/exemplar/styled.png progress=false ckpt=/work/main/src/sketchpatch/assets/checkpoints/hatched.ckpt clean_paper=0 clean_detached=0 order=bfs

# stylize st_recipe
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.stylize method=st input=/work/main/outputs/heldout/test/hatched/sketches output=/work/main/outputs/heldout/test/hatched/stylized/st_recipe exemplar=/work/main/outputs/heldout/test/hatched/exemplar/styled.png progress=false ckpt=/work/main/outputs/heldout/test/hatched/train/st/checkpoints/last.ckpt clean_paper=0 clean_detached=0 order=bfs

# stylize pix2pix
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.stylize method=pix2pix input=/work/main/outputs/heldout/test/hatched/sketches output=/work/main/outputs/heldout/test/hatched/stylized/pix2pix exemplar=/work/main/outputs/heldout/test/hatched/exemplar/styled.png progress=false ckpt=/work/main/outputs/heldout/test/hatched/train/pix2pix/checkpoints/last.ckpt clean_paper=0 clean_detached=0

# stylize pbcg
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.stylize method=pbcg input=/work/main/outputs/heldout/test/hatched/sketches output=/work/main/outputs/heldout/test/hatched/stylized/pbcg exemplar=/work/main/outputs/heldout/test/hatched/exemplar/styled.png progress=false ckpt=/work/main/outputs/heldout/test/hatched/cache/cyclegan-hatched-38ddde5e7df3711b4cbc/last.ckpt

# stylize image_analogies
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.stylize method=image_analogies input=/work/main/outputs/heldout/test/hatched/sketches output=/work/main/outputs/heldout/test/hatched/stylized/image_analogies exemplar=/work/main/outputs/heldout/test/hatched/exemplar/styled.png progress=false image_analogies.exemplar.styled=/work/main/outputs/heldout/test/hatched/exemplar/styled.png image_analogies.exemplar.plain=/work/main/outputs/heldout/test/hatched/exemplar/plain.png image_analogies.levels=3

# stylize gpdm
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.stylize method=gpdm input=/work/main/outputs/heldout/test/hatched/sketches output=/work/main/outputs/heldout/test/hatched/stylized/gpdm exemplar=/work/main/outputs/heldout/test/hatched/exemplar/styled.png progress=false gpdm.exemplar.styled=/work/main/outputs/heldout/test/hatched/exemplar/styled.png
