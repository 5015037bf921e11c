# train st
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.train style=double style.size=384 style.stroke_width=6.0 experiment=demo seed=0 data.mining.rotation_step=15.0 data.mining.stride=12 trainer.precision=bf16-mixed trainer.enable_progress_bar=false paths.cache_dir=/work/main/outputs/compare/double/cache model.generator.ngf=16 model.generator.n_blocks=3 model.discriminator.ndf=16 model.schedule.unit=step model.schedule.n_constant=600 model.schedule.n_decay=200 data.batch_size=32 trainer.max_steps=1600 preview.enabled=false hydra.run.dir=/work/main/outputs/compare/double/train/st

# train pix2pix
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.train style=double style.size=384 style.stroke_width=6.0 experiment=demo seed=0 data.mining.rotation_step=15.0 data.mining.stride=12 trainer.precision=bf16-mixed trainer.enable_progress_bar=false paths.cache_dir=/work/main/outputs/compare/double/cache model.generator.ngf=16 model.generator.n_blocks=3 model.discriminator.ndf=16 model.schedule.unit=step model.schedule.n_constant=600 model.schedule.n_decay=200 data.batch_size=32 trainer.max_steps=1600 preview.enabled=false data.hybrid.rule=none hydra.run.dir=/work/main/outputs/compare/double/train/pix2pix

# train pbcg
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.train_baseline baseline=pbcg style=double style.size=384 style.stroke_width=6.0 experiment=demo seed=0 data.mining.rotation_step=15.0 data.mining.stride=12 trainer.precision=bf16-mixed trainer.enable_progress_bar=false paths.cache_dir=/work/main/outputs/compare/double/cache pairing.model.generator.ngf=16 pairing.model.generator.n_blocks=3 pairing.model.discriminator.ndf=16 pairing.model.schedule.unit=step pairing.model.schedule.n_constant=300 pairing.model.schedule.n_decay=100 pairing.batch_size=16 ++pairing.trainer.max_steps=800 pairing.trainer.max_epochs=1000 hydra.run.dir=/work/main/outputs/compare/double/train/pbcg

# train fscg
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.train_baseline baseline=fscg style=double style.size=384 style.stroke_width=6.0 experiment=demo seed=0 data.mining.rotation_step=15.0 data.mining.stride=12 trainer.precision=bf16-mixed trainer.enable_progress_bar=false paths.cache_dir=/work/main/outputs/compare/double/cache fscg.model.generator.ngf=16 fscg.model.generator.n_blocks=3 fscg.model.discriminator.ndf=16 fscg.model.schedule.unit=step fscg.model.schedule.n_constant=300 fscg.model.schedule.n_decay=100 fscg.resolution=128 fscg.rotation_step=10.0 fscg.batch_size=4 fscg.trainer.max_steps=800 fscg.trainer.max_epochs=1000 hydra.run.dir=/work/main/outputs/compare/double/train/fscg

# stylize st
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.stylize method=st input=/work/main/outputs/compare/double/sketches output=/work/main/outputs/compare/double/stylized/st exemplar=/work/main/outputs/compare/double/exemplar/styled.png progress=false ckpt=/work/main/outputs/compare/double/train/st/checkpoints/last.ckpt order=bfs

# stylize pix2pix
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.stylize method=pix2pix input=/work/main/outputs/compare/double/sketches output=/work/main/outputs/compare/double/stylized/pix2pix exemplar=/work/main/outputs/compare/double/exemplar/styled.png progress=false ckpt=/work/main/outputs/compare/double/train/pix2pix/checkpoints/last.ckpt

# stylize pbcg
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.stylize method=pbcg input=/work/main/outputs/compare/double/sketches output=/work/main/outputs/compare/double/stylized/pbcg exemplar=/work/main/outputs/compare/double/exemplar/styled.png progress=false ckpt=/work/main/outputs/compare/double/cache/cyclegan-double-31116c913b356ef1d0bb/last.ckpt

# stylize fscg
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.stylize method=fscg input=/work/main/outputs/compare/double/sketches output=/work/main/outputs/compare/double/stylized/fscg exemplar=/work/main/outputs/compare/double/exemplar/styled.png progress=false ckpt=/work/main/outputs/compare/double/train/fscg/checkpoints/last.ckpt

# stylize image_analogies
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.stylize method=image_analogies input=/work/main/outputs/compare/double/sketches output=/work/main/outputs/compare/double/stylized/image_analogies exemplar=/work/main/outputs/compare/double/exemplar/styled.png progress=false image_analogies.exemplar.styled=/work/main/outputs/compare/double/exemplar/styled.png image_analogies.exemplar.plain=/work/main/outputs/compare/double/exemplar/plain.png image_analogies.levels=3

# stylize nst
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.stylize method=nst input=/work/main/outputs/compare/double/sketches output=/work/main/outputs/compare/double/stylized/nst exemplar=/work/main/outputs/compare/double/exemplar/styled.png progress=false nst.exemplar.builtin=double nst.steps=200
