"""CT volume -> humerus surface mesh (thesis 4.2.3).

Threshold the bone (HU >= ``threshold_hu``), keep the humerus as the largest connected bone
component (the glenoid / scapula in the field of view are separate components; 26-connectivity),
fill its cavities, run marching cubes at the threshold on the HU volume restricted to that
component (sub-voxel surface), map to patient coordinates (LPS, mm) and decimate by quadric
edge collapse (fast_simplification, the algorithm of MeshLab's filter) to ``n_nodes`` vertices.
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


def ct_to_mesh(ct: CTVolume, threshold_hu: float, n_nodes: int | None) -> trimesh.Trimesh:
    """Humerus surface from a CT volume, decimated to ``n_nodes`` vertices (None: no decimation)."""
    return reduced(ct_surface(ct, threshold_hu), n_nodes, ct.path)


def reduced(surface: trimesh.Trimesh, n_nodes: int | None, path) -> trimesh.Trimesh:
    """The full surface of :func:`ct_surface` decimated to ``n_nodes`` (None: as it is) and checked;
    ``ct_to_mesh(ct, t, n) == reduced(ct_surface(ct, t), n, ct.path)``, so one surface serves
    several node counts (the sensitivity analysis of the node count). ``surface`` is not changed."""
    mesh = surface
    if n_nodes is not None and len(mesh.vertices) > n_nodes:
        mesh = decimate(mesh, n_nodes)
    check_mesh(mesh, path)
    return mesh


def ct_surface(ct: CTVolume, threshold_hu: float) -> trimesh.Trimesh:
    """The humerus surface at full resolution (marching cubes, cleaned), not yet checked."""
    mask = humerus_mask(ct, threshold_hu)
    # HU of the humerus component only (others set to air), padded so the surface closes
    low = float(min(ct.hu.min(), threshold_hu - 1000.0))
    # every voxel outside the component below the threshold, every voxel inside above it:
    # the iso-surface is the component's boundary, placed by the HU values (sub-voxel)
    below = threshold_hu - 1.0
    vol = np.where(mask, np.maximum(ct.hu, threshold_hu + 1.0), np.minimum(ct.hu, below))
    vol = np.where(ndimage.binary_dilation(mask, iterations=2), vol, low)
    vol = np.pad(vol, 1, constant_values=low)
    verts, faces, _, _ = marching_cubes(vol, level=threshold_hu, spacing=(1.0, 1.0, 1.0))
    verts -= 1.0  # undo the padding (index units)
    idx = np.column_stack([verts, np.ones(len(verts))])
    xyz = (idx @ ct.affine.T)[:, :3]
    return _clean(trimesh.Trimesh(xyz, faces, process=True))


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
