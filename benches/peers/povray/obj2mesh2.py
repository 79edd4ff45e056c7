#!/usr/bin/env python3
"""Convert a Wavefront OBJ (v / f lines, as `vitrum gen` writes) into a
POV-Ray `mesh2` declared as MESH, in POV's left-handed y-up coordinates
(vitrum (x, y, z) -> POV <x, z, y>, as glass.pov's macro P does).

usage: obj2mesh2.py IN.obj OUT.inc
"""
import sys


def main(src, dst):
    verts, faces = [], []
    with open(src) as f:
        for line in f:
            w = line.split()
            if not w:
                continue
            if w[0] == "v":
                verts.append((w[1], w[3], w[2]))
            elif w[0] == "f":
                idx = [int(x.split("/")[0]) for x in w[1:]]
                idx = [i - 1 if i > 0 else len(verts) + i for i in idx]
                for k in range(1, len(idx) - 1):
                    faces.append((idx[0], idx[k], idx[k + 1]))
    with open(dst, "w") as o:
        o.write("#declare MESH = mesh2 {\n  vertex_vectors { %d,\n" % len(verts))
        o.write(",\n".join("    <%s, %s, %s>" % v for v in verts))
        o.write("\n  }\n  face_indices { %d,\n" % len(faces))
        o.write(",\n".join("    <%d, %d, %d>" % t for t in faces))
        o.write("\n  }\n  inside_vector <0, 1, 0>\n}\n")
    print(f"{dst}: {len(faces)} triangles, {len(verts)} vertices")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
