"""CT volume -> humerus surface mesh (thesis 4.2.3).

Threshold the bone (HU >= ``threshold_hu``), keep the humerus as the largest connected bone
component (the glenoid / scapula in the field of view are separate components; 26-connectivity),
fill its cavities, run marching cubes on the HU volume restricted to that component (sub-voxel
surface), map to patient coordinates (LPS, mm) and decimate by quadric edge collapse
(fast_simplification, the algorithm of MeshLab's filter) to ``n_nodes`` vertices.

Where the surface lies between a voxel inside and one outside (config ``geometry.surface_level``):

* ``threshold`` (the thesis): where the HU crosses the segmentation threshold. A voxel that the
  bone fills by a share f holds about f x (cortical HU) + (1 - f) x (soft tissue), so at 400 HU
  and a cortex of 1400 HU the surface passes where the bone fills 29 % of a voxel: outside the
  bone, by a fifth of a voxel (0.2 mm in the slice, 0.3 mm across 1.5 mm slices). The model is
  then too large by that, which the magnification scan takes up (about -0.5 % on the demo).
* ``half_maximum``: where the HU crosses half way between the soft tissue and the local
  cortical maximum (the half-maximum edge of CT densitometry), i.e. where the bone fills half of
  the voxel: the local maximum is the highest HU of the component within ``HALF_MAX_REACH``
  voxels, the soft tissue the median HU of the voxels two layers outside the component. Each
  edge voxel's HU is rescaled by them, so that the surface sits at its own half maximum where
  the cortex is thin or dense (a fixed level would not).
"""

from __future__ import annotations

import numpy as np
import trimesh
from scipy import ndimage
from skimage.measure import marching_cubes

from rtsa.errors import InputDataError
from rtsa.io import CTVolume, check_mesh


def humerus_mask(ct: CTVolume, threshold_hu: float) -> np.ndarray:
    bone = ct.hu >= threshold_hu
    if not bone.any():
        raise InputDataError(ct.path, f"no voxel at or above the bone threshold {threshold_hu} HU")
    lab, n = ndimage.label(bone, structure=np.ones((3, 3, 3)))
    sizes = np.bincount(lab.ravel())[1:]
    keep = lab == (int(np.argmax(sizes)) + 1)
    return ndimage.binary_fill_holes(keep)


def ct_to_mesh(ct: CTVolume, threshold_hu: float, n_nodes: int | None, *, surface: str = "threshold") -> trimesh.Trimesh:
    """Humerus surface from a CT volume, decimated to ``n_nodes`` vertices (None: no decimation);
    ``surface``: config geometry.surface_level (module doc)."""
    return reduced(ct_surface(ct, threshold_hu, surface=surface), n_nodes, ct.path)


def reduced(surface: trimesh.Trimesh, n_nodes: int | None, path) -> trimesh.Trimesh:
    """The full surface of :func:`ct_surface` decimated to ``n_nodes`` (None: as it is) and checked;
    ``ct_to_mesh(ct, t, n) == reduced(ct_surface(ct, t), n, ct.path)``, so one surface serves
    several node counts (the sensitivity analysis of the node count). ``surface`` is not changed."""
    mesh = surface
    if n_nodes is not None and len(mesh.vertices) > n_nodes:
        mesh = decimate(mesh, n_nodes)
    check_mesh(mesh, path)
    return mesh


HALF_MAX_REACH = 2  # half_maximum: the local cortical maximum is taken within this many voxels


def ct_surface(ct: CTVolume, threshold_hu: float, *, surface: str = "threshold") -> trimesh.Trimesh:
    """The humerus surface at full resolution (marching cubes, cleaned), not yet checked;
    ``surface``: where it lies between the voxels (module doc)."""
    mask = humerus_mask(ct, threshold_hu)
    if surface == "threshold":
        # HU of the humerus component only (others set to air), padded so the surface closes
        low = float(min(ct.hu.min(), threshold_hu - 1000.0))
        # every voxel outside the component below the threshold, every voxel inside above it:
        # the iso-surface is the component's boundary, placed by the HU values (sub-voxel)
        below = threshold_hu - 1.0
        vol = np.where(mask, np.maximum(ct.hu, threshold_hu + 1.0), np.minimum(ct.hu, below))
        level = threshold_hu
    elif surface == "half_maximum":
        # the rescaled HU (0 soft tissue, 1 the local cortex): every voxel outside the component
        # below 0.5, every voxel inside it above 0.5 except its outermost layer, whose own value
        # places the surface within it (sub-voxel; module doc)
        low, level, eps = -1.0, 0.5, 1e-3
        rel = _half_maximum(ct.hu, mask)
        edge = mask & ~ndimage.binary_erosion(mask)
        vol = np.where(mask & ~edge, np.maximum(rel, level + eps), np.where(mask, rel, np.minimum(rel, level - eps)))
    else:
        raise ValueError(f"surface_level must be 'threshold' or 'half_maximum', got {surface!r}")
    vol = np.where(ndimage.binary_dilation(mask, iterations=2), vol, low)
    vol = np.pad(vol, 1, constant_values=low)
    verts, faces, _, _ = marching_cubes(vol, level=level, spacing=(1.0, 1.0, 1.0))
    verts -= 1.0  # undo the padding (index units)
    idx = np.column_stack([verts, np.ones(len(verts))])
    xyz = (idx @ ct.affine.T)[:, :3]
    return _clean(trimesh.Trimesh(xyz, faces, process=True))


def _half_maximum(hu: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """HU rescaled so that 0 is the soft tissue around the component and 1 its local cortical
    maximum (module doc); the surface is then the 0.5 iso-surface. Voxels further than
    HALF_MAX_REACH from the component get 0 (they are not used)."""
    size = 2 * HALF_MAX_REACH + 1
    inside = np.where(mask, hu, -np.inf)
    peak = ndimage.maximum_filter(inside, size=size, mode="nearest")
    ring1 = ndimage.binary_dilation(mask) & ~mask
    ring2 = ndimage.binary_dilation(mask, iterations=2) & ~mask & ~ring1
    soft = float(np.median(hu[ring2])) if ring2.any() else float(np.median(hu[~mask]))
    span = np.where(np.isfinite(peak), peak - soft, np.nan)
    with np.errstate(invalid="ignore", divide="ignore"):
        out = np.where(np.isfinite(span) & (span > 0), (hu - soft) / span, 0.0)
    return out


def _clean(mesh: trimesh.Trimesh) -> trimesh.Trimesh:
    """Drop degenerate and duplicate faces (marching cubes on noisy HU makes a few)."""
    mesh.update_faces(mesh.nondegenerate_faces())
    mesh.update_faces(mesh.unique_faces())
    mesh.remove_unreferenced_vertices()
    if mesh.volume < 0:
        mesh.invert()
    return mesh


def decimate(mesh: trimesh.Trimesh, n_nodes: int) -> trimesh.Trimesh:
    """Quadric edge collapse to about ``n_nodes`` vertices (a closed mesh has V = F/2 + 2)."""
    import fast_simplification

    target_faces = max(8, 2 * int(n_nodes) - 4)
    out = mesh
    reduction = 1.0 - target_faces / len(mesh.faces)
    if reduction <= 0:
        return mesh
    # a collapse can leave a non-manifold edge: retry with other aggressiveness settings
    for agg in (7, 5, 6, 4, 8):
        v, f = fast_simplification.simplify(np.asarray(mesh.vertices, np.float64), np.asarray(mesh.faces),
                                            reduction, agg=agg)
        out = _clean(trimesh.Trimesh(v, f, process=True))
        if out.is_watertight:
            return out
    return out
