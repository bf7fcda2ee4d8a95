"""Physics cloth for the benchmark's ground truth: NVIDIA Newton's Style3D solver, on CPU through Warp.

The training synthesis (``synth/solver.py``) shapes a garment by skinning, ARAP and collision
projection: no gravity, no dynamics, no wrinkles. Benchmark garments get more physics, as real
clothes do: the synthesis result on the posed body is the start, the template is the rest shape,
and the cloth then falls and settles for ``ClothConfig.seconds`` under gravity with stretch and
bending stiffness, friction and collisions against the body (a static triangle-mesh collider) and
itself (vertex-face). So a body-fit baseline that recovers the training solver exactly still misses
what the physics adds.

Measured on the 2-core CPU (T-shirt, 5,038 vertices, 1 simulated second, 2 substeps): about 5 s per
garment after Warp's one-off kernel compile (about 30 s the first time, cached in ~/.cache/warp).
Warp runs CPU kernels on one thread.

Newton and Warp come with the ``benchmark`` extra and are imported only when a drape is simulated.
"""

import contextlib
import io
import time
from dataclasses import dataclass, field

import numpy as np

from garmentkit.benchmark.config import ClothConfig
from garmentkit.errors import GarmentkitError
from garmentkit.geometry import MeshQuery

#: What a user without the extra is told (as one line) when physics truth is to be made.
MISSING_EXTRA = "the physics benchmark needs the 'benchmark' extra: pip install 'garmentkit[benchmark]'"


@dataclass
class Drape:
    """A simulated garment: ``vertices`` (M, 3), the share of its vertices inside the body before
    and after, and the seconds it took."""

    vertices: np.ndarray
    inside_before: float
    inside_after: float
    seconds: float
    info: dict = field(default_factory=dict)


#: The benchmark's cloth runs on the CPU everywhere, so its ground truth is the same on every machine.
DEVICE = "cpu"


def _physics():
    """``warp``, ``newton`` and Newton's Style3D solver module, imported on first use; a
    ``GarmentkitError`` naming the ``benchmark`` extra if either package is missing."""
    try:
        import warp as wp
        import newton
        from newton.solvers import SolverStyle3D, style3d
    except ImportError as exc:
        raise GarmentkitError(MISSING_EXTRA) from exc
    wp.config.log_level = wp.LOG_ERROR  # no "module loaded" lines, no "no CUDA driver" warning on CPU machines
    return wp, newton, SolverStyle3D, style3d


def flat_panels(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Style3D's 2D rest shape ("sewing panels") when a garment has none: every triangle its own
    flat panel with the 3D triangle's edge lengths, so stretch rests at the template and bending at flat.
    Returns panel vertices (3F, 2) and panel faces (F, 3)."""
    a, b, c = (vertices[faces[:, k]] for k in range(3))
    first, second = b - a, c - a
    length = np.linalg.norm(first, axis=1).clip(min=1e-12)
    panels = np.zeros((len(faces), 3, 2))
    panels[:, 1, 0] = length
    panels[:, 2, 0] = (first * second).sum(axis=1) / length
    panels[:, 2, 1] = np.linalg.norm(np.cross(first, second), axis=1) / length
    return panels.reshape(-1, 2), np.arange(3 * len(faces)).reshape(-1, 3)


#: A start triangle smaller than this share of its rest area counts as collapsed (Newton drops those).
COLLAPSED_AREA = 1e-3


def _areas(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    v = np.asarray(vertices, np.float32)  # Newton checks the float32 particle positions
    return np.linalg.norm(np.cross(v[faces[:, 1]] - v[faces[:, 0]], v[faces[:, 2]] - v[faces[:, 0]]), axis=1) / 2


def restore_collapsed(pushed: np.ndarray, start: np.ndarray, faces: np.ndarray, rest: np.ndarray) -> np.ndarray:
    """``pushed`` with the vertices of triangles the push-out collapsed (two vertices pushed onto one
    surface point) put back where they started: the body contact pushes them out during the
    simulation instead. Newton silently drops degenerate triangles and then fails on its edge count."""
    faces = np.asarray(faces, np.int64)
    collapsed = _areas(pushed, faces) < COLLAPSED_AREA * _areas(rest, faces)
    out = pushed.copy()
    corners = np.unique(faces[collapsed])
    out[corners] = start[corners]
    return out


def drape(rest: np.ndarray, start: np.ndarray, faces: np.ndarray, body_vertices: np.ndarray, body_faces: np.ndarray,
          cfg: ClothConfig) -> Drape:
    """Simulate the garment ``faces`` from ``start`` (M, 3) on the static posed body, with rest
    shape ``rest`` (the template), for ``cfg.seconds``. Raises ``ValueError`` when the simulation
    diverges (non-finite vertices), ``GarmentkitError`` without the ``benchmark`` extra."""
    wp, newton, SolverStyle3D, style3d = _physics()
    began = time.perf_counter()
    body_vertices, body_faces = np.asarray(body_vertices, np.float32), np.asarray(body_faces, np.int32)
    body = MeshQuery(body_vertices, body_faces)
    inside_before = float((body.signed_distance(start) < 0).mean())
    start = np.asarray(start, np.float64)
    if cfg.push_out > 0:
        start = restore_collapsed(np.asarray(body.push_outside(start, cfg.push_out), np.float64), start, faces, rest)
    panel_vertices, panel_faces = flat_panels(np.asarray(rest, np.float64), np.asarray(faces, np.int64))
    with wp.ScopedDevice(DEVICE):
        builder = newton.ModelBuilder(up_axis=newton.Axis.Z, gravity=(0.0, 0.0, -9.81))
        SolverStyle3D.register_custom_attributes(builder)
        style3d.add_cloth_mesh(
            builder, pos=wp.vec3(0.0, 0.0, 0.0), rot=wp.quat_identity(), vel=wp.vec3(0.0, 0.0, 0.0),
            panel_verts=panel_vertices.tolist(), panel_indices=panel_faces.ravel().tolist(),
            vertices=start.tolist(), indices=np.asarray(faces, np.int64).ravel().tolist(), density=cfg.density, scale=1.0,
            particle_radius=cfg.particle_radius, tri_aniso_ke=wp.vec3(*cfg.stretch_stiffness),
            edge_aniso_ke=wp.vec3(*cfg.bend_stiffness))
        contact = newton.ModelBuilder.ShapeConfig(ke=cfg.contact_stiffness, kd=cfg.contact_damping, mu=cfg.friction)
        builder.add_shape_mesh(body=-1, mesh=newton.Mesh(body_vertices, body_faces.ravel()), cfg=contact)
        model = builder.finalize()
        model.soft_contact_ke, model.soft_contact_kd, model.soft_contact_mu = cfg.contact_stiffness, cfg.contact_damping, cfg.friction
        with contextlib.redirect_stdout(io.StringIO()):  # it prints its precompute time
            solver = SolverStyle3D(model, config=SolverStyle3D.Config(iterations=cfg.iterations, linear_iterations=cfg.linear_iterations))
        # solver.collision carries the body contacts too: self-collision is limited to vertex-face by
        # zeroing the edge-edge and untangling stiffnesses (3x slower on CPU with them)
        solver.collision.radius = cfg.particle_radius
        solver.collision.stiff_ee = solver.collision.stiff_ef = 0.0
        pipeline = newton.CollisionPipeline(model, soft_contact_gap=cfg.contact_gap)
        contacts = pipeline.contacts()
        state, next_state, control = model.state(), model.state(), model.control()
        solver.rebuild_bvh(state)
        dt = 1.0 / cfg.fps / cfg.substeps
        for _ in range(int(round(cfg.seconds * cfg.fps)) * cfg.substeps):
            pipeline.collide(state, contacts)
            state.clear_forces()
            solver.step(state, next_state, control, contacts, dt)
            state, next_state = next_state, state
        wp.synchronize()
        vertices = state.particle_q.numpy().astype(np.float64)
        speed = float(np.linalg.norm(state.particle_qd.numpy(), axis=1).mean())
    if not np.isfinite(vertices).all():
        raise ValueError("the cloth simulation diverged (non-finite vertices); lower cloth.seconds or raise cloth.substeps")
    inside_after = float((body.signed_distance(vertices) < 0).mean())
    return Drape(vertices, inside_before, inside_after, time.perf_counter() - began, {"final_mean_speed_m_s": speed})
