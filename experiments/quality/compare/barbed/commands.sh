# train pix2pix
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.train style=barbed style.size=384 style.stroke_width=6.0 experiment=demo seed=0 data.mining.rotation_step=15.0 data.mining.stride=12 trainer.precision=bf16-mixed trainer.enable_progress_bar=false paths.cache_dir=/work/main/outputs/compare/barbed/cache model.generator.ngf=16 model.generator.n_blocks=3 model.discriminator.ndf=16 model.schedule.unit=step model.schedule.n_constant=750 model.schedule.n_decay=250 data.batch_size=32 trainer.max_steps=2000 preview.enabled=false data.hybrid.rule=none hydra.run.dir=/work/main/outputs/compare/barbed/train/pix2pix

# train pbcg
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.train_baseline baseline=pbcg style=barbed style.size=384 style.stroke_width=6.0 experiment=demo seed=0 data.mining.rotation_step=15.0 data.mining.stride=12 trainer.precision=bf16-mixed trainer.enable_progress_bar=false paths.cache_dir=/work/main/outputs/compare/barbed/cache pairing.model.generator.ngf=16 pairing.model.generator.n_blocks=3 pairing.model.discriminator.ndf=16 pairing.model.schedule.unit=step pairing.model.schedule.n_constant=375 pairing.model.schedule.n_decay=125 pairing.batch_size=16 ++pairing.trainer.max_steps=1000 pairing.trainer.max_epochs=1000 hydra.run.dir=/work/main/outputs/compare/barbed/train/pbcg

# stylize st
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.stylize method=st input=/work/main/outputs/compare/barbed/sketches output=/work/main/outputs/compare/barbed/stylized/st exemplar=/work/main/outputs/compare/barbed/exemplar/styled.png progress=false ckpt=src/sketchpatch/assets/checkpoints/barbed.ckpt clean_paper=0 clean_detached=0 order=bfs

# stylize pix2pix
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.stylize method=pix2pix input=/work/main/outputs/compare/barbed/sketches output=/work/main/outputs/compare/barbed/stylized/pix2pix exemplar=/work/main/outputs/compare/barbed/exemplar/styled.png progress=false ckpt=/work/main/outputs/compare/barbed/train/pix2pix/checkpoints/last.ckpt clean_paper=0 clean_detached=0

# stylize pbcg
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.stylize method=pbcg input=/work/main/outputs/compare/barbed/sketches output=/work/main/outputs/compare/barbed/stylized/pbcg exemplar=/work/main/outputs/compare/barbed/exemplar/styled.png progress=false ckpt=/work/main/outputs/compare/barbed/cache/cyclegan-barbed-833aaee484e31f5e7ed2/last.ckpt

# stylize image_analogies
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.stylize method=image_analogies input=/work/main/outputs/compare/barbed/sketches output=/work/main/outputs/compare/barbed/stylized/image_analogies exemplar=/work/main/outputs/compare/barbed/exemplar/styled.png progress=false image_analogies.exemplar.styled=/work/main/outputs/compare/barbed/exemplar/styled.png image_analogies.exemplar.plain=/work/main/outputs/compare/barbed/exemplar/plain.png image_analogies.levels=3

# stylize gpdm
OMP_NUM_THREADS=1 /work/main/.venv/bin/python -m sketchpatch.stylize method=gpdm input=/work/main/outputs/compare/barbed/sketches output=/work/main/outputs/compare/barbed/stylized/gpdm exemplar=/work/main/outputs/compare/barbed/exemplar/styled.png progress=false gpdm.exemplar.styled=/work/main/outputs/compare/barbed/exemplar/styled.png
