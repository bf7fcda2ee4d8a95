"""``garmentkit retarget [IMAGE | CLIP | PHOTOS]`` and ``garmentkit export RESULT``."""

import time
from pathlib import Path

import typer

from garmentkit.cli import OVERRIDES_HELP
from garmentkit.config import load_config
from garmentkit.errors import InputError

DEFAULT_PHOTO = "astronaut.jpg"


#: How the first lines name the model that served (``Retargeted.model``).
MODEL_WORDS = {"universal": "universal model, no garment training", "crnet": "its own CRNet"}


def _split_image(image: str | None, overrides: list[str]) -> tuple[Path, list[str]]:
    """The photo (the embedded default when none is given) and the overrides; a first argument
    that looks like ``key=value`` and is not a file is an override."""
    from garmentkit.paths import ASSETS_DIR

    if image is not None and "=" in image and not Path(image).exists():
        return ASSETS_DIR / DEFAULT_PHOTO, [image, *overrides]
    return (Path(image) if image is not None else ASSETS_DIR / DEFAULT_PHOTO), overrides


def _ms(seconds: float) -> str:
    return f"{seconds * 1000:.0f} ms"


def _settings(overrides: list[str], person: int | None, box: str | None, stem: str, out: Path | None):
    """The config, the ``--box`` as numbers (refused with ``--person``) and the output folder."""
    from garmentkit.cli.detect import _parse_box

    cfg = load_config(overrides)
    user_box = _parse_box(box) if box is not None else None
    if person is not None and user_box is not None:
        raise InputError("use either --person or --box, not both")
    return cfg, user_box, out or Path(cfg.output_dir) / "retarget" / f"{stem}-{cfg.garment}"


def retarget(
    image: str = typer.Argument(None, help="Photo of a person, a video clip (.mp4, .avi, .mov, .mkv, .webm), or many "
                                           "photos: a folder, a quoted glob or a .txt list "
                                           "[default: the embedded public-domain astronaut portrait]."),
    overrides: list[str] = typer.Argument(None, help=OVERRIDES_HELP),
    out: Path = typer.Option(None, "--out", help="Output folder [default: <output_dir>/retarget/<photo>-<garment>]."),
    person: int = typer.Option(None, "--person", help="Which person in a group photo (0 = largest)."),
    box: str = typer.Option(None, "--box", help="Look for the person inside x0,y0,x1,y1 (original pixels)."),
    mask: Path = typer.Option(None, "--mask", help="Your clothing mask (same size as the photo; non-zero = garment)."),
    texture: Path = typer.Option(None, "--texture", help="Re-texture the garment with this image (through its UVs)."),
    no_refine: bool = typer.Option(False, "--no-refine", help="The feed-forward CRNet result, without online refinement."),
    checkpoint: Path = typer.Option(None, "--checkpoint", help="Checkpoint folder [default: the garment's registered or shipped one]."),
    jobs: int = typer.Option(None, "--jobs", min=1, help="Many photos: worker processes [default: 1]; with --ray, "
                                                         "tasks [default: one per CPU of the cluster]."),
    ray: bool = typer.Option(False, "--ray", help="Many photos: run them as Ray tasks (the ray extra; see docs/batch.md)."),
    ray_address: str = typer.Option(None, "--ray-address", help="With --ray: the cluster to join [default: $RAY_ADDRESS, "
                                                                "else a local Ray instance]."),
) -> None:
    """Fit a garment to the person in a photo (detect -> CRNet -> refine) and export mesh (OBJ, GLB),
    camera, silhouette mask, overlay, other views and diagnostics into one folder.

    Examples: `garmentkit retarget` (the embedded photo), `garmentkit retarget me.jpg garment=longsleeve --texture denim.png`.

    A video clip is retargeted whole, frame by frame (two fitted at a time in worker processes:
    `video.fit_processes`), the person followed and the garment and camera smoothed over a few frames
    (`video.every`, `video.max_frames`, `video.smooth_sigma`): overlay.mp4,
    frames/NNNNN.obj, cameras.json, video.json, viewer.html.

    Many photos (`garmentkit retarget photos/ garment=tshirt --out OUT/ --jobs 2`): one result folder
    per photo under OUT, with OUT/summary.csv and OUT/summary.json; run it again to finish a stopped batch.
    """
    from garmentkit.batch.inputs import is_batch

    photo, overrides = _split_image(image, list(overrides or []))
    if is_batch(str(photo)):
        if mask is not None or box is not None:
            raise InputError("--mask and --box are for one photo, not a batch")
        return _retarget_batch(str(photo), overrides, out, person, texture, no_refine, checkpoint, jobs, ray, ray_address)
    if jobs is not None or ray or ray_address is not None:
        raise InputError("--jobs, --ray and --ray-address are for many photos (a folder, a glob or a .txt list)")

    import json

    from tqdm import tqdm

    from garmentkit.api import Fitter
    from garmentkit.frontend.image_io import load_image, load_mask
    from garmentkit.retargeting.export import check_output_folder
    from garmentkit.retargeting.result import RESULT_FILE
    from garmentkit.retargeting.video import is_video

    if is_video(photo):
        return _retarget_video(photo, overrides, out, person, box, mask, texture, no_refine, checkpoint)
    cfg, user_box, folder = _settings(overrides, person, box, photo.stem, out)
    check_output_folder(folder)
    tick = time.perf_counter()
    fitter = Fitter(cfg, checkpoint, refine=not no_refine)
    loaded = time.perf_counter() - tick
    rgb = load_image(photo)
    user_mask = load_mask(mask, rgb.shape[:2]) if mask is not None else None
    with tqdm(total=2, desc="retarget", unit="step", leave=False, dynamic_ncols=True, disable=None) as bar:
        bar.set_postfix_str("detect, fit, refine")
        fit = fitter(rgb, user_mask, person, user_box)
        bar.update()
        bar.set_postfix_str("export")
        tick = time.perf_counter()
        summary = json.loads((fit.save(folder, texture) / RESULT_FILE).read_text())
        export_seconds = time.perf_counter() - tick
        bar.update()
    result = fit.retargeted
    s = result.seconds
    typer.echo(f"garment      {fitter.bundle.name}: {MODEL_WORDS[result.model]} ({fitter.checkpoint})")
    first = (f"universal {_ms(s['universal'])}, body fit {_ms(s.get('bodyfit', 0.0))}" if result.model == "universal"
             else f"CRNet {_ms(s['crnet'])}")
    typer.echo(f"time         load {_ms(loaded)}, detect {_ms(s['detect'])}, {first}, "
               f"refine {_ms(s.get('refine', 0.0))} (iterations {'/'.join(map(str, result.iterations))}), export {_ms(export_seconds)}")
    b, a = result.before, result.after
    typer.echo(f"L_c          {b['Lc_pct']:.2f} % -> {a['Lc_pct']:.2f} % of the crop; L_d {b['Ld_pct']:.2f} % -> {a['Ld_pct']:.2f} %")
    sil = summary["measures"]["silhouette"]
    typer.echo(f"silhouette   IoU {sil['silhouette_iou']:.2f} with the clothing mask, {100 * sil['inside_person']:.0f} % inside the person")
    for warning in summary["warnings"]:
        typer.echo(f"warning      {warning}")
    typer.echo(f"wrote        {folder} (overlay.png, garment.obj, garment.glb, camera.json, mask.png, views.png, diagnostic.png, result.json)")


def _retarget_batch(source: str, overrides: list[str], out: Path | None, person: int | None, texture: Path | None,
                    no_refine: bool, checkpoint: Path | None, jobs: int | None, ray: bool, ray_address: str | None) -> None:
    """``retarget PHOTOS``: every photo through ``garmentkit.batch``, locally or as Ray tasks; a line of counts."""
    import functools

    from garmentkit.batch.local import run_local
    from garmentkit.batch.on_ray import run_on_ray
    from garmentkit.batch.records import FAILED
    from garmentkit.batch.run import run_batch
    from garmentkit.batch.worker import Settings

    cfg = load_config(overrides)  # a bad key or value stops here, before any worker starts
    folder = out or Path(cfg.output_dir) / "retarget" / f"batch-{cfg.garment}"
    settings = Settings(str(folder.absolute()), tuple(overrides), not no_refine, str(checkpoint) if checkpoint else None,
                        str(texture) if texture else None, person)
    engine = (functools.partial(run_on_ray, tasks=jobs, address=ray_address) if ray
              else functools.partial(run_local, processes=jobs or 1))
    run = run_batch(source, settings, cfg.garment, engine)
    failed = [r for r in run.summary["photos"] if r["status"] == FAILED]
    for r in failed[:10]:
        typer.echo(f"failed       {r['photo']}: {r['reason']}")
    if len(failed) > 10:
        typer.echo(f"failed       ... and {len(failed) - 10} more (summary.csv)")
    pace = f", {run.seconds_per_photo:.2f} s a photo amortised" if run.seconds_per_photo is not None else ""
    typer.echo(f"batch        {run.done} done, {run.failed} failed, {run.skipped} skipped (already done) of "
               f"{len(run.summary['photos'])} photos in {run.seconds:.0f} s{pace}; summary {run.summary_files[0]} "
               f"and {run.summary_files[1].name}, {run.index.name} to look at them (garmentkit view {run.index.parent})")


def _retarget_video(clip_path: Path, overrides: list[str], out: Path | None, person: int | None, box: str | None,
                    mask: Path | None, texture: Path | None, no_refine: bool, checkpoint: Path | None) -> None:
    """``retarget CLIP``: every frame through ``retarget.video.retarget_video``, with a progress bar and a summary."""
    from tqdm import tqdm

    from garmentkit.components import retargeter as load_retargeter
    from garmentkit.retargeting.export import load_texture
    from garmentkit.retargeting.video import Clip, VideoOptions, check_video_folder, retarget_video

    if mask is not None:
        raise InputError("--mask is for photos; in a video the clothing is segmented in every frame")
    cfg, user_box, folder = _settings(overrides, person, box, clip_path.stem, out)
    check_video_folder(folder)
    clip = Clip.open(clip_path)
    video_cfg = cfg.video
    tick = time.perf_counter()
    retargeter = load_retargeter(cfg, checkpoint)
    loaded = time.perf_counter() - tick
    texture_image, _ = load_texture(texture, retargeter.bundle)
    options = VideoOptions(refine=not no_refine, person=person, box=user_box, texture=texture_image, alpha=cfg.export.overlay_alpha)
    total = clip.planned(video_cfg.every, video_cfg.max_frames)
    with tqdm(total=total, desc="retarget", unit="frame", leave=False, dynamic_ncols=True, disable=None) as bar:
        done = retarget_video(retargeter, clip, video_cfg, folder, options, on_frame=lambda _: bar.update())
    _echo_video_summary(done.summary, loaded)
    typer.echo(f"wrote        {done.folder} (overlay.mp4, frames/*.obj, cameras.json, video.json)")


def _echo_video_summary(summary: dict, loaded: float) -> None:
    """The video result in a few lines: frames, speed, losses, temporal stability."""
    s, stability = summary, summary["temporal_stability"]
    mode = "refined" if s["refined"] else "feed-forward, no refinement"
    coherence = s["coherence"]
    mode += f", smoothed over {coherence['smooth_sigma_frames']:g} frames" if coherence["smooth_sigma_frames"] else ", not smoothed"
    typer.echo(f"garment      {s['garment']}: {MODEL_WORDS[s['model']]} ({s['checkpoint']})")
    typer.echo(f"frames       {s['frames']} of the clip's {s['clip_frames']} (every {s['every']}, video.max_frames={s['max_frames']}): "
               f"{s['retargeted']} retargeted, {len(s['skipped'])} without a person")
    typer.echo(f"time         load {_ms(loaded)}, {s['frames_per_second']:.2f} frames/s ({mode})")
    b, a = s["mean_losses"]["before"], s["mean_losses"]["after"]
    typer.echo(f"L_c          {b['Lc_pct']:.2f} % -> {a['Lc_pct']:.2f} % of the crop; "
               f"L_d {b['Ld_pct']:.2f} % -> {a['Ld_pct']:.2f} % (means over frames)")
    typer.echo(f"stability    {_stability(stability['canonical'])} on the 3D garment (paper Eq. 9; 1 = smooth, paper 1.37 refined); "
               f"{_stability(stability['camera'])} on the exported camera-frame meshes")
    for warning in s.get("warnings", []):
        typer.echo(f"warning      {warning}")


def _stability(entry: dict) -> str:
    return "n/a (needs 3 consecutive frames)" if entry["mean"] is None else f"{entry['mean']:.3f}"


def export_result(
    result: Path = typer.Argument(..., help="A folder written by `garmentkit retarget`."),
    overrides: list[str] = typer.Argument(None, help=OVERRIDES_HELP),
    out: Path = typer.Option(None, "--out", help="Write to this folder instead of replacing RESULT."),
    texture: Path = typer.Option(None, "--texture", help="Re-texture the garment with this image (through its UVs)."),
) -> None:
    """Redo the export of a retarget result (e.g. with another texture or views), without the network."""
    from garmentkit.components import load_garment
    from garmentkit.retargeting.export import export
    from garmentkit.retargeting.result import RetargetState

    cfg = load_config(list(overrides or []))
    state = RetargetState.load(result)
    done = export(state, load_garment(state.garment), cfg.export, cfg.loss, out or result, texture)
    typer.echo(f"wrote        {done.folder}")


def register(app: typer.Typer) -> None:
    app.command("retarget")(retarget)
    app.command("export")(export_result)
