"""``garmentkit retarget [IMAGE]`` and ``garmentkit export RESULT``."""

import time
from pathlib import Path

import typer

from garmentkit.cli import OVERRIDES_HELP
from garmentkit.config import load_config
from garmentkit.errors import InputError

DEFAULT_PHOTO = "astronaut.jpg"


def _split_image(image: str | None, overrides: list[str]) -> tuple[Path, list[str]]:
    """The photo (the embedded default when none is given) and the overrides; a first argument
    that looks like ``key=value`` and is not a file is an override."""
    from garmentkit.paths import ASSETS_DIR

    if image is not None and "=" in image and not Path(image).exists():
        return ASSETS_DIR / DEFAULT_PHOTO, [image, *overrides]
    return (Path(image) if image is not None else ASSETS_DIR / DEFAULT_PHOTO), overrides


def _ms(seconds: float) -> str:
    return f"{seconds * 1000:.0f} ms"


def retarget(
    image: str = typer.Argument(None, help="Photo of a person [default: the embedded public-domain astronaut portrait]."),
    overrides: list[str] = typer.Argument(None, help=OVERRIDES_HELP),
    out: Path = typer.Option(None, "--out", help="Output folder [default: <output_dir>/retarget/<photo>-<garment>]."),
    person: int = typer.Option(None, "--person", help="Which person in a group photo (0 = largest)."),
    box: str = typer.Option(None, "--box", help="Look for the person inside x0,y0,x1,y1 (original pixels)."),
    mask: Path = typer.Option(None, "--mask", help="Your clothing mask (same size as the photo; non-zero = garment)."),
    texture: Path = typer.Option(None, "--texture", help="Re-texture the garment with this image (through its UVs)."),
    no_refine: bool = typer.Option(False, "--no-refine", help="The feed-forward CRNet result, without online refinement."),
    checkpoint: Path = typer.Option(None, "--checkpoint", help="Checkpoint folder [default: the garment's registered or shipped one]."),
) -> None:
    """Fit a garment to the person in a photo (detect -> CRNet -> refine) and export mesh (OBJ, GLB),
    camera, silhouette mask, overlay, other views and diagnostics into one folder.

    Examples: `garmentkit retarget` (the embedded photo), `garmentkit retarget me.jpg garment=longsleeve --texture denim.png`.
    """
    from tqdm import tqdm

    from garmentkit.cli.detect import _parse_box
    from garmentkit.frontend.image_io import load_image, load_mask
    from garmentkit.retarget.config import ExportConfig
    from garmentkit.retarget.export import check_output_folder, export
    from garmentkit.retarget.retargeter import Retargeter

    photo, overrides = _split_image(image, list(overrides or []))
    cfg = load_config(overrides)
    user_box = _parse_box(box) if box is not None else None
    if person is not None and user_box is not None:
        raise InputError("use either --person or --box, not both")
    folder = out or Path(cfg.output_dir) / "retarget" / f"{photo.stem}-{cfg.garment}"
    check_output_folder(folder)
    tick = time.perf_counter()
    retargeter = Retargeter(cfg, checkpoint)
    loaded = time.perf_counter() - tick
    rgb = load_image(photo)
    user_mask = load_mask(mask, rgb.shape[:2]) if mask is not None else None
    export_cfg = ExportConfig(**{k: list(v) if k == "views" else v for k, v in cfg.export.items()})
    with tqdm(total=2, desc="retarget", unit="step", leave=False, dynamic_ncols=True, disable=None) as bar:
        bar.set_postfix_str("detect, CRNet, refine")
        result = retargeter.run(rgb, user_mask, person, user_box, refine=not no_refine)
        bar.update()
        bar.set_postfix_str("export")
        tick = time.perf_counter()
        done = export(result.state(), retargeter.bundle, export_cfg, folder, texture)
        result.seconds["export"] = time.perf_counter() - tick
        bar.update()
    s = result.seconds
    typer.echo(f"garment      {retargeter.bundle.name} (checkpoint {retargeter.checkpoint})")
    typer.echo(f"time         load {_ms(loaded)}, detect {_ms(s['detect'])}, CRNet {_ms(s['crnet'])}, "
               f"refine {_ms(s.get('refine', 0.0))} (iterations {'/'.join(map(str, result.iterations))}), export {_ms(s['export'])}")
    b, a = result.before, result.after
    typer.echo(f"L_c          {b['Lc_pct']:.2f} % -> {a['Lc_pct']:.2f} % of the crop; L_d {b['Ld_pct']:.2f} % -> {a['Ld_pct']:.2f} %")
    sil = done.summary["measures"]["silhouette"]
    typer.echo(f"silhouette   IoU {sil['silhouette_iou']:.2f} with the clothing mask, {100 * sil['inside_person']:.0f} % inside the person")
    typer.echo(f"wrote        {folder} (overlay.png, garment.obj, garment.glb, camera.json, mask.png, views.png, diagnostic.png, result.json)")


def export_result(
    result: Path = typer.Argument(..., help="A folder written by `garmentkit retarget`."),
    overrides: list[str] = typer.Argument(None, help=OVERRIDES_HELP),
    out: Path = typer.Option(None, "--out", help="Write to this folder instead of replacing RESULT."),
    texture: Path = typer.Option(None, "--texture", help="Re-texture the garment with this image (through its UVs)."),
) -> None:
    """Redo the export of a retarget result (e.g. with another texture or views), without the network."""
    from garmentkit.components import load_garment
    from garmentkit.retarget.config import ExportConfig
    from garmentkit.retarget.export import export
    from garmentkit.retarget.result import RetargetState

    cfg = load_config(list(overrides or []))
    state = RetargetState.load(result)
    export_cfg = ExportConfig(**{k: list(v) if k == "views" else v for k, v in cfg.export.items()})
    done = export(state, load_garment(state.garment), export_cfg, out or result, texture)
    typer.echo(f"wrote        {done.folder}")


def register(app: typer.Typer) -> None:
    app.command("retarget")(retarget)
    app.command("export")(export_result)
