"""Rewrite the shipped terrain meshes from terrains.json: python terrains/regenerate.py"""

from physedit.terrain.shipped import regenerate

if __name__ == "__main__":
    for path in regenerate():
        print(f"wrote {path} ({path.stat().st_size / 1e6:.2f} MB)")
