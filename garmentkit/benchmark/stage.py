"""The ``benchmark`` stage: every configured method on the garment's held-out set (and real photos).

Builds the set (``benchmark.dataset``; resumable), detects each photo once and runs the methods
that have no stored result for it (``benchmark.results``: killing the stage and running it again
redoes nothing finished), then writes ``benchmark.md`` / ``benchmark.json`` (Table 1 shaped: mean
± std per method, seconds per image) and ``benchmark.png`` (Fig. 7: each method's garment over the
first photos) into ``<benchmark.dir or output_dir/benchmark>/<garment>/``.
"""

import dataclasses
import json
from pathlib import Path

import cv2
from tqdm import tqdm

from garmentkit.atomic import write_png, write_text_atomic
from garmentkit.benchmark.annotated import AnnotatedSource
from garmentkit.benchmark.clips import measure_stability
from garmentkit.benchmark.config import BenchmarkConfig
from garmentkit.benchmark.methods import ORACLE, REFINED, Methods
from garmentkit.benchmark.report import (ANNOTATED_MEASURES, REAL_MEASURES, SYNTHETIC_MEASURES, figure, markdown_table, person_box, speed_line,
                                         stability_table, summarise)
from garmentkit.benchmark.results import MethodStore
from garmentkit.benchmark.sources import RealSource, SyntheticSource
from garmentkit.config_checks import updated
from garmentkit.errors import InputError
from garmentkit.garment.bundle import GarmentBundle
from garmentkit.photo import require_clothing
from garmentkit.stages import StageContext, StageResult
from garmentkit.synth.sample import SampleGenerator

REPORT_MD, REPORT_JSON, FIGURE = "benchmark.md", "benchmark.json", "benchmark.png"
ANNOTATED_FIGURE = "benchmark_annotated.png"
#: The paper's temporal stability with online refinement (Eq. 9).
PAPER_STABILITY = 1.37


def benchmark_root(cfg, bundle: GarmentBundle) -> Path:
    """Where the garment's benchmark sets, results and reports live."""
    return Path(cfg.benchmark.dir or Path(cfg.output_dir) / "benchmark") / bundle.name


class BenchmarkStage:
    """See the module docstring."""

    def __init__(self, context: StageContext) -> None:
        self.context = context

    def run(self, bundle: GarmentBundle) -> StageResult:
        cfg = updated(self.context.config, {"garment": bundle.name})
        context, bench, progress = dataclasses.replace(self.context, config=cfg), cfg.benchmark, self.context.progress
        root = benchmark_root(cfg, bundle)
        generator = SampleGenerator(bundle, context.body, cfg)
        real = RealSource(Path(bench.real_photos), bundle, cfg) if bench.real_photos else None  # a bad folder fails first
        annotated = AnnotatedSource(Path(bench.annotated_photos), bundle) if bench.annotated_photos else None
        methods = Methods(context, generator)
        synthetic = SyntheticSource(cfg, generator, root)
        with tqdm(total=len(synthetic.photos.missing()), desc=f"benchmark set {bundle.name}", unit="photo",
                  disable=not progress, dynamic_ncols=True) as bar:
            built = synthetic.photos.build(generator, on_photo=lambda _: bar.update())
        frontend = context.frontend
        tables = {"synthetic": _evaluate(synthetic, methods, frontend, bundle, root / "results", progress)}
        if real is not None:
            tables["real"] = _evaluate(real, methods, frontend, bundle, root / "results", progress)
        if annotated is not None:
            tables["annotated"] = _evaluate(annotated, methods, frontend, bundle, root / "results", progress)
        summary, text = _tables(bench, bundle, methods, synthetic, real, annotated, tables)
        summary["built_photos"] = built
        clips = measure_stability(bench, generator, methods, root / "results", progress)
        if clips:
            summary["temporal_stability"] = clips
            text.append(stability_table(clips, PAPER_STABILITY))
        text += [f"- {method}: left out, {reason}" for method, reason in methods.unavailable.items()]
        root.mkdir(parents=True, exist_ok=True)
        write_text_atomic(root / REPORT_MD, "\n\n".join(text) + "\n")
        write_text_atomic(root / REPORT_JSON, json.dumps(summary, indent=1) + "\n")
        files = [root / REPORT_MD, root / REPORT_JSON]
        grid = _figure(synthetic, tables["synthetic"], bundle, bench.figure_photos)
        if grid is not None:
            files.append(write_png(root / FIGURE, cv2.cvtColor(grid, cv2.COLOR_RGB2BGR)))
        grid = _annotated_figure(annotated, tables["annotated"], bundle, bench.figure_photos) if annotated is not None else None
        if grid is not None:
            files.append(write_png(root / ANNOTATED_FIGURE, cv2.cvtColor(grid, cv2.COLOR_RGB2BGR)))
        return StageResult(root, files, summary)


def _tables(bench: BenchmarkConfig, bundle: GarmentBundle, methods: Methods, synthetic: SyntheticSource,
            real: RealSource | None, annotated: AnnotatedSource | None,
            tables: dict[str, dict[str, MethodStore]]) -> tuple[dict, list[str]]:
    """The JSON summary and the Markdown parts of the synthetic, real and annotated tables (with the speed line)."""
    summary = {"garment": bundle.name, "set": synthetic.key, "num_images": bench.num_images,
               "unavailable": methods.unavailable,
               "synthetic": summarise(_records(synthetic, tables["synthetic"]), SYNTHETIC_MEASURES),
               "results_folders": {m: store.folder.name for m, store in tables["synthetic"].items()}}
    title = (f"{bundle.name}: {bench.num_images} held-out benchmark photos (physics-draped, seed {bench.seed}, "
             f"set {synthetic.key}); {_detected(summary['synthetic'])} detected")
    text = [markdown_table(summary["synthetic"], SYNTHETIC_MEASURES, title)]
    main = methods.main_ablation()
    speed = speed_line(summary["synthetic"], f"crnet-{main}{REFINED}") if main else ""
    if speed:
        text.append(speed)
    if real is not None:
        summary["real"] = summarise(_records(real, tables["real"]), REAL_MEASURES)
        summary["real_folder"] = bench.real_photos
        text.append(markdown_table(summary["real"], REAL_MEASURES,
                                   f"real photos of {bench.real_photos} (no ground truth); {_detected(summary['real'])} detected"))
    if annotated is not None:
        summary["annotated"] = summarise(_records(annotated, tables["annotated"]), ANNOTATED_MEASURES)
        summary["annotated_folder"] = bench.annotated_photos
        text.append(markdown_table(summary["annotated"], ANNOTATED_MEASURES,
                                   f"real photos of {bench.annotated_photos} with human-annotated garment and person masks "
                                   f"(not optimised by refinement); {_detected(summary['annotated'])} detected"))
    return summary, text


def _figure(synthetic: SyntheticSource, stores: dict[str, MethodStore], bundle: GarmentBundle, count: int):
    """Fig. 7: the first ``count`` photos every method detected, each method's garment over them (None: no such photo)."""
    shown = _fitted_by_all(synthetic.names, stores, count)
    if not shown:
        return None
    panels = [{"truth": synthetic.truth(n).as_stored(), **{m: s.load(n, arrays=True) for m, s in stores.items()}} for n in shown]
    photos = [synthetic.photos.load(int(n)) for n in shown]
    return figure([p.image for p in photos], panels, bundle, [person_box(p.truth["person_mask"]) for p in photos])


def _fitted_by_all(names: list[str], stores: dict[str, MethodStore], count: int) -> list[str]:
    """The first ``count`` photos of ``names`` every method has a result for (the figures' rows)."""
    return [n for n in names if all(s.load(n).record.get("detected") for s in stores.values())][:count]


def _annotated_figure(source: AnnotatedSource, stores: dict[str, MethodStore], bundle: GarmentBundle, count: int):
    """The first ``count`` annotated photos every method fitted, each method's garment over them and
    the annotated garment's outline on every panel (None: no such photo)."""
    shown = _fitted_by_all(source.names, stores, count)
    if not shown:
        return None
    images = [source.image(n) for n in shown]
    masks = [source.masks(n, image.shape[:2]) for n, image in zip(shown, images)]
    panels = [{m: s.load(n, arrays=True) for m, s in stores.items()} for n in shown]
    return figure(images, panels, bundle, [person_box(person) for _, person in masks], [garment for garment, _ in masks])


def _detected(summary: dict[str, dict]) -> str:
    entry = next(iter(summary.values()))
    return f"{entry['detected']}/{entry['photos']}"


def _evaluate(source, methods: Methods, frontend, bundle: GarmentBundle, results: Path, progress: bool) -> dict[str, MethodStore]:
    """Each method's results on ``source``, after running what is missing."""
    names = [m for m in methods.names if m != ORACLE or hasattr(source, "oracle")]  # the truth's row: where truth is
    stores = {m: MethodStore(results, source.key, m, methods.key(m), {"source": source.key}) for m in names}
    spec = bundle.spec
    for name in tqdm(source.names, desc=f"benchmark {source.key}", unit="photo", disable=not progress, dynamic_ncols=True):
        pending = [m for m in names if not stores[m].done(name)]
        stale = [m for m in names if m not in pending and stores[m].stale(name, source.scoring)]
        if not pending and not stale:
            continue
        image = source.image(name)
        try:
            detection = frontend.run(image, spec.segmentation_classes, reach=spec.torso_reach)
            require_clothing(detection)  # a photo no method can use counts as not detected, for all alike
        except InputError as exc:
            for m in pending:
                stores[m].save(name, {"detected": False, "error": str(exc)})
            continue
        for m in stale:  # scored by an older scoring: score the stored garment again
            stored = stores[m].load(name, arrays=True)
            stores[m].update(name, {**stored.record, **source.score(name, detection, stored.vertices, stored.camera_vector)})
        detect_s = sum(detection.timings_ms.values()) / 1000.0
        oracle = source.oracle(name, detection) if ORACLE in pending else None
        outputs = methods.run(pending, image, detection, oracle) if pending else {}
        for m, out in outputs.items():
            record = {"detected": True, "seconds": out.seconds, "detect_s": detect_s,
                      **source.score(name, detection, out.vertices, out.camera)}
            stores[m].save(name, record, out.vertices, out.camera, detection.crop, detection.image_size)
    return stores


def _records(source, stores: dict[str, MethodStore]) -> dict[str, list[dict]]:
    return {m: [store.load(n).record for n in source.names] for m, store in stores.items()}
