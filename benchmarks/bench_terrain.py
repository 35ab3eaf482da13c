"""Terrain query throughput of physedit against trimesh ray casting and closest points, in one run.

For a 20k-face bump grid (the case the design targets) and the shipped stairs, rubble and rough
bumps, on seeded random points over the footprint:
- height: Terrain.height_at against downward rays with trimesh's plain ray_triangle intersector
  (rtree candidates, the baseline) and with its embree intersector (embreex, float32);
- distance: Terrain.signed_distance for points up to 30 cm from the surface against
  trimesh.proximity.closest_point (unsigned; rtree candidates);
- twin: the time Terrain.to_hfield(0.05) takes and the errors it reports.

Times are medians over repeats; throughput in points per second; "x plain" is physedit's throughput
over the plain-ray baseline's. Agreement columns give the largest difference to physedit [m].
Run: python benchmarks/bench_terrain.py [--points N] [--repeats N]
"""

from __future__ import annotations

import argparse
import statistics
import time
import timeit

import numpy as np
import trimesh
from trimesh.ray.ray_pyembree import RayMeshIntersector as EmbreeRays
from trimesh.ray.ray_triangle import RayMeshIntersector as PlainRays

from physedit.terrain import Terrain, bumps, shipped


def median_seconds(action, repeats: int) -> float:
    return statistics.median(timeit.repeat(action, number=1, repeat=repeats))


def ray_heights(intersector, terrain: Terrain, xy: np.ndarray) -> np.ndarray:
    start = terrain.height_range[1] + 1.0
    origins = np.c_[xy, np.full(len(xy), start)]
    directions = np.tile([0.0, 0.0, -1.0], (len(xy), 1))
    locations, rays, _ = intersector.intersects_location(origins, directions, multiple_hits=False)
    heights = np.full(len(xy), np.nan)
    heights[rays] = locations[:, 2]
    return heights


def bench(name: str, terrain: Terrain, points: int, repeats: int, rng: np.random.Generator) -> None:
    (x0, y0), (x1, y1) = terrain.bounds
    xy = rng.uniform([x0, y0], [x1, y1], (points, 2))
    plain_xy = xy[: max(points // 10, 1000)]  # the baseline is slow: a tenth of the points
    ours = median_seconds(lambda: terrain.height_at(xy), repeats)
    embree = EmbreeRays(terrain.mesh)
    embree_time = median_seconds(lambda: ray_heights(embree, terrain, xy), repeats)
    plain = PlainRays(terrain.mesh)
    plain_time = median_seconds(lambda: ray_heights(plain, terrain, plain_xy), max(1, repeats // 3))
    heights = terrain.height_at(xy)
    embree_gap = np.nanmax(np.abs(ray_heights(embree, terrain, xy) - heights))
    plain_gap = np.nanmax(np.abs(ray_heights(plain, terrain, plain_xy) - heights[: len(plain_xy)]))
    rate, embree_rate, plain_rate = points / ours, points / embree_time, len(plain_xy) / plain_time
    print(
        f"{name:12s} {len(terrain.mesh.faces):7d} height  {ours * 1e3:8.1f} ms {rate / 1e6:7.2f} M/s | "
        f"embree {embree_rate / 1e6:6.2f} M/s (gap {embree_gap:.1e}) | plain {plain_rate / 1e6:7.4f} M/s "
        f"(gap {plain_gap:.1e}) | x plain {rate / plain_rate:7.0f}, x embree {rate / embree_rate:5.1f}"
    )
    near = np.c_[xy, heights + rng.uniform(0.0, 0.3, points)]
    terrain.signed_distance(near[:10])  # builds the distance index once
    distance_time = median_seconds(lambda: terrain.signed_distance(near), max(1, repeats // 2))
    few = near[:2000]
    closest_time = median_seconds(lambda: trimesh.proximity.closest_point(terrain.mesh, few), 1)
    _, reference, _ = trimesh.proximity.closest_point(terrain.mesh, few)
    distance_gap = np.max(np.abs(np.abs(terrain.signed_distance(few)) - reference))
    distance_rate, closest_rate = points / distance_time, len(few) / closest_time
    print(
        f"{'':12s} {'':7s} distance {distance_time * 1e3:7.1f} ms {distance_rate / 1e6:7.3f} M/s | trimesh closest "
        f"{closest_rate / 1e3:6.1f} k/s (gap {distance_gap:.1e}) | x trimesh {distance_rate / closest_rate:5.0f}"
    )
    start = time.perf_counter()
    twin = terrain.to_hfield(0.05)
    print(
        f"{'':12s} {'':7s} twin 5 cm {time.perf_counter() - start:6.2f} s, {twin.shape[0]}x{twin.shape[1]}: max "
        f"{twin.max_error_m * 1e3:.3f} mm, mean {twin.mean_error_m * 1e3:.4f} mm, "
        f"{twin.within_1mm_share:.1%} within 1 mm"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--points", type=int, default=100_000, help="query points per terrain (default 100000)"
    )
    parser.add_argument(
        "--repeats", type=int, default=5, help="repeats per timing (median; default 5)"
    )
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    start = time.perf_counter()
    grid = bumps(resolution=0.2)
    print(
        f"built the 20k-face bump grid in {time.perf_counter() - start:.3f} s (mesh, normals, face index)"
    )
    print(
        f"{args.points} points per terrain; baseline rays on a tenth of them; medians of {args.repeats}"
    )
    bench("bumps_20k", grid, args.points, args.repeats, rng)
    for name in ("stairs_up", "rubble", "rough_bumps"):
        bench(name, shipped(name), args.points, args.repeats, rng)


if __name__ == "__main__":
    main()
