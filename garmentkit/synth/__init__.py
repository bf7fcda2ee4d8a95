"""The synthesize stage: garment deformations and the 2D body input, at 100k-sample scale.

``garmentkit synthesize garment=NAME synth.num_samples=N`` writes a sharded data set of tuples
``(s, ΔM, C)`` plus what the losses and the benchmark need (see ``sample.py`` for the arrays and
``dataset.py`` for the layout); ``garmentkit preview-synth garment=NAME`` draws a few samples.
Modules: ``samplers`` (shape, pose, camera), ``solver`` (deformation), ``sample`` (one sample),
``dataset`` (shards, manifest, resume, workers), ``preview`` (PNG grid).

Scale and clusters. Every shard is a pure function of (garment, config, seed, shard index), so
shards can be made in any order, on any machine, into one shared folder:

- locally: ``synth.workers`` processes (default 2) each make whole shards;
- by hand or with a scheduler: give each machine a slice, e.g.
  ``garmentkit synthesize garment=dress synth=paper synth.shards=0-49`` on one and
  ``synth.shards=50-99`` on another, with ``synth.dir`` on shared storage;
- Hydra's multirun launchers (joblib, Submitit/SLURM, Ray) sweep the same key:
  ``python -m garmentkit.synth.run -m synth.shards=0-19,20-39,...`` is not needed: call
  ``garmentkit.synth.dataset.synthesize(load_config([... , "synth.shards=K"]))`` from any job
  runner (a Ray task per shard range is three lines).

Re-running resumes: finished shards are skipped, a killed run leaves no partial shard (atomic
writes). Each run rewrites ``manifest.json`` from what is on disk; after a distributed run, one
last ``garmentkit synthesize ...`` without ``synth.shards`` makes any missing shard and writes the
complete manifest. A changed config lands in a new folder (named by its hash), never mixed with
old shards.
"""
