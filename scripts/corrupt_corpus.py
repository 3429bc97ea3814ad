#!/usr/bin/python3
"""Make a corpus of damaged OpenVDB files from the shared Mantaflow scenes (no pyopenvdb needed).

    /usr/bin/python3 scripts/corrupt_corpus.py --shared /work/shared/data --out DIR \
        [--count N (default 240)] [--seed S (default 17)] [--subset K]

Reads SHARED/scenes/<scene>/vdb/<scene>_NNNN.vdb, parses the OpenVDB layout (file version 222+,
as OpenVDB 10 / Blender 3.4 write it) into byte regions and writes damaged copies plus
DIR/manifest.json, a list of cases {name, scene, frame, source, kind, region, offset, xor | length,
grid, file, valid_vdb}. Regions: "header" (magic, versions, UUID, file metadata, grid count),
"descriptor" (per grid: name, type, instance parent, three offsets), "grid-meta" (compression
flags, grid metadata, transform), "topology" (tree topology, up to the grid's block pos), "data"
(leaf buffers, block pos to end pos). Kinds: "flip" (one bit), "truncate", "edit" (renamed
density, no density, empty, random bytes, text, a valid VDB of frame 1). The same seed gives the
same corpus; --subset K writes a stratified K of the N cases (every region and kind, names as in
the full corpus). Every shared file is parsed first, down to the end of each tree's topology, and
any file whose layout does not parse stops the script (exit 1).
"""
import argparse, collections, json, os, random, struct, sys

SCENES = ["offset_plume", "shelf_plume", "small_fire", "two_colours"]
FRAMES = [12, 24, 12, 24, 6, 18]  # frames 12 and 24 twice as often as the others
REGIONS = ["header", "descriptor", "grid-meta", "topology", "data"]
VALUE_SIZE = {"float": 4, "double": 8, "int32": 4, "int64": 8, "bool": 1,
              "vec3s": 12, "vec3d": 24, "vec3i": 12}
HALF_SIZE = {"float": 2, "double": 2, "vec3s": 6, "vec3d": 6}  # real types saved as half
# Bytes read by each map's read() in openvdb/math/Maps.h (Vec3d = 24 bytes, Mat4d = 128).
MAP_SIZE = {"AffineMap": 128, "UnitaryMap": 128, "ScaleMap": 120, "UniformScaleMap": 120,
            "TranslationMap": 24, "ScaleTranslateMap": 144, "UniformScaleTranslateMap": 144}
COMPRESS_ZIP, COMPRESS_ACTIVE_MASK, COMPRESS_BLOSC = 1, 2, 4


class LayoutError(Exception):  # the file does not have the layout parse_vdb expects
    pass


class Reader:
    """Little-endian reads from a byte string, with bounds checks."""

    def __init__(self, data, pos=0):
        self.data, self.pos = data, pos

    def take(self, n):
        if n < 0 or self.pos + n > len(self.data):
            raise LayoutError(f"read of {n} bytes at {self.pos} runs past the end ({len(self.data)})")
        self.pos += n
        return self.data[self.pos - n:self.pos]

    def num(self, fmt):
        return struct.unpack("<" + fmt, self.take(struct.calcsize(fmt)))[0]

    def string(self):  # u32 length, then the bytes (take() checks the length)
        return self.take(self.num("I")).decode("latin-1")

    def metadata(self):
        """A MetaMap: u32 count, then name, type name, u32 size and value per entry.
        Returns {name: offset of the value's size field}."""
        count, where = self.num("I"), {}
        if count > 10000:
            raise LayoutError(f"{count} metadata entries at {self.pos - 4}")
        for _ in range(count):
            name, _ = self.string(), self.string()
            where[name] = self.pos
            self.take(self.num("I"))
        return where


popcount = lambda mask: int.from_bytes(mask, "little").bit_count()


def skip_values(r, nvalues, nactive, vt, half, compression):
    """io::readCompressedValues for one internal node's values."""
    meta = r.num("B")
    if meta > 6:
        raise LayoutError(f"value metadata {meta} at {r.pos - 1}")
    if meta in (2, 4, 5):  # one or two inactive values
        r.take(VALUE_SIZE[vt] * (2 if meta == 5 else 1))
    if meta in (3, 4, 5):  # selection mask
        r.take(nvalues // 8)
    count = nactive if (compression & COMPRESS_ACTIVE_MASK and meta != 6) else nvalues
    if compression & (COMPRESS_BLOSC | COMPRESS_ZIP):
        n = r.num("q")  # compressed size; <= 0 means -n raw bytes
        r.take(abs(n))
    else:
        r.take(count * (HALF_SIZE[vt] if half and vt in HALF_SIZE else VALUE_SIZE[vt]))


def skip_node(r, dims, level, vt, half, compression):
    """InternalNode/LeafNode::readTopology: masks, values, then the children in mask order."""
    nbits = 1 << (3 * dims[level])
    if level == len(dims) - 1:
        r.take(nbits // 8)  # leaf: its value mask only
        return
    child_mask, value_mask = r.take(nbits // 8), r.take(nbits // 8)
    skip_values(r, nbits, popcount(value_mask), vt, half, compression)
    for _ in range(popcount(child_mask)):
        skip_node(r, dims, level + 1, vt, half, compression)


def topology_end(data, pos, tree_type, half, compression):
    """Where Tree::readTopology starting at pos stops (it must be the grid's block pos)."""
    parts = tree_type.split("_")
    if len(parts) < 3 or parts[0] != "Tree" or parts[1] not in VALUE_SIZE:
        raise LayoutError(f"unknown tree type {tree_type!r}")
    vt, dims = parts[1], [int(p) for p in parts[2:]]
    r = Reader(data, pos)
    if r.num("I") != 1:
        raise LayoutError(f"buffer count at {pos} is not 1")
    r.take(VALUE_SIZE[vt])  # background
    ntiles, nchildren = r.num("I"), r.num("I")
    span = 1 << (3 * sum(dims))
    for _ in range(ntiles):
        r.take(12 + VALUE_SIZE[vt] + 1)
    for _ in range(nchildren):
        origin = struct.unpack("<3i", r.take(12))
        if any(c % span for c in origin):
            raise LayoutError(f"root child origin {origin} at {r.pos - 12} is not on the {span} grid")
        skip_node(r, dims, 0, vt, half, compression)
    return r.pos


def parse_vdb(data):
    """The byte regions of a VDB file: {region: [(start, end, grid)]} plus field offsets."""
    r = Reader(data)
    if r.num("q") != 0x56444220:
        raise LayoutError("bad magic")
    version = r.num("I")
    r.num("I"), r.num("I")  # library major, minor
    if version < 222 or r.num("B") != 1:
        raise LayoutError(f"file version {version} or no grid offsets: not supported")
    uuid = r.take(36).decode("latin-1")
    if uuid.count("-") != 4:
        raise LayoutError(f"bad UUID {uuid!r}")
    r.metadata()
    lay = {"version_at": 8, "count_at": r.pos, "grids": [], "regions": {k: [] for k in REGIONS}}
    ngrids = r.num("I")
    lay["regions"]["header"].append((0, r.pos, ""))
    for _ in range(ngrids):
        start = r.pos
        name = r.string()
        gtype, parent = r.string(), r.string()
        offsets_at = r.pos
        gpos, bpos, epos = r.num("q"), r.num("q"), r.num("q")
        if not (gpos == r.pos and gpos <= bpos <= epos <= len(data)):
            raise LayoutError(f"grid {name!r}: offsets {gpos}, {bpos}, {epos} out of order")
        half = gtype.endswith("_HalfFloat")
        g = Reader(data, gpos)
        compression = g.num("I")
        meta = g.metadata()
        transform = g.string()
        if transform in MAP_SIZE and not parent:
            g.take(MAP_SIZE[transform])
            topo = g.pos
            end = topology_end(data, topo, gtype[:-len("_HalfFloat")] if half else gtype, half, compression)
            if end != bpos:
                raise LayoutError(f"grid {name!r}: topology ends at {end}, block pos is {bpos}")
        else:
            topo = gpos  # unknown transform: [grid pos, block pos) counts as topology
        lay["grids"].append({"name": name, "type": gtype, "half": half, "name_at": start,
                             "meta_name_at": meta.get("name"),
                             "offsets_at": offsets_at, "pos": (gpos, topo, bpos, epos)})
        for region, a, b in [("descriptor", start, gpos), ("grid-meta", gpos, topo),
                             ("topology", topo, bpos), ("data", bpos, epos)]:
            if b > a:
                lay["regions"][region].append((a, b, name))
        r.pos = epos
    if r.pos != len(data):
        raise LayoutError(f"last grid ends at {r.pos}, file has {len(data)} bytes")
    return lay


def load_all(shared):
    """Parse every shared VDB file; stop loudly on the first that does not parse."""
    files = {}
    for scene in SCENES:
        for frame in range(1, 25):
            path = os.path.join(shared, "scenes", scene, "vdb", f"{scene}_{frame:04d}.vdb")
            with open(path, "rb") as f:
                data = f.read()
            try:
                lay = parse_vdb(data)
            except (LayoutError, struct.error) as e:
                sys.exit(f"corrupt_corpus.py: {path}: the VDB layout does not parse: {e}")
            names = [g["name"] for g in lay["grids"]]
            if "density" not in names or "velocity" not in names:
                sys.exit(f"corrupt_corpus.py: {path}: no density/velocity grid among {names}")
            files[(scene, frame)] = (path, data, lay)
    return files


def rename_grid(data, lay, grid, new):
    """The file with one grid renamed, in its descriptor and its "name" metadata (both a u32
    length and the bytes), every stored offset after them shifted to match."""
    g = next(g for g in lay["grids"] if g["name"] == grid)
    spots = sorted(a for a in (g["name_at"], g["meta_name_at"]) if a is not None)
    delta = len(new) - len(grid)
    shift = lambda p: p + delta * sum(1 for a in spots if a < p)
    out, last = bytearray(), 0
    for a in spots:
        out += data[last:a] + struct.pack("<I", len(new)) + new
        last = a + 4 + struct.unpack_from("<I", data, a)[0]
    out += data[last:]
    for h in lay["grids"]:
        for i in range(3):
            (v,) = struct.unpack_from("<q", data, h["offsets_at"] + 8 * i)
            struct.pack_into("<q", out, shift(h["offsets_at"]) + 8 * i, shift(v))
    return bytes(out)


def make_cases(files, count, rng):
    """[(case, bytes)] in corpus order; counts scale with --count (240: 70+70 flips outside
    the data, 58 in the data, 36 truncations, 6 edits)."""
    rest = max(count - 6, 0)
    n_hd, n_gt, n_data = round(0.3 * rest), round(0.3 * rest), round(0.25 * rest)
    plan = ([("flip", "header")] * (n_hd - n_hd // 2) + [("flip", "descriptor")] * (n_hd // 2) +
            [("flip", "grid-meta")] * (n_gt // 2) + [("flip", "topology")] * (n_gt - n_gt // 2) +
            [("flip", "data")] * n_data)
    trunc_regions = ["header", "descriptor", "grid-meta", "topology", "data", "data"]
    plan += [("truncate", trunc_regions[i % 6]) for i in range(rest - len(plan))]
    cases, header_flips = [], 0
    for i, (kind, region) in enumerate(plan):
        scene, frame = SCENES[i % 4], rng.choice(FRAMES)
        path, data, lay = files[(scene, frame)]
        start, end, grid = rng.choice(lay["regions"][region])
        offset = rng.randrange(start + (kind == "truncate"), end)
        case = {"scene": scene, "frame": frame, "source": path, "kind": kind, "region": region,
                "offset": offset, "grid": grid}
        if kind == "flip":
            if region == "header" and header_flips < 6:  # file version, then grid count
                field = lay["version_at"] if header_flips % 2 == 0 else lay["count_at"]
                case["offset"] = offset = field + rng.randrange(4)
                header_flips += 1
            case["xor"] = 1 << rng.randrange(8)
            body = bytearray(data)
            body[offset] ^= case["xor"]
        else:
            case["length"] = offset
            body = data[:offset]
        cases.append((case, bytes(body)))
    cases += make_edits(files, rng)
    return cases[:count] if count < len(cases) else cases


def make_edits(files, rng):
    """The six hand-made cases, spread over the scenes, all at frame 12."""
    out = []
    def add(scene, region, edit, body, valid=False, offset=0, grid=""):
        path = files[(scene, 12)][0]
        out.append(({"scene": scene, "frame": 12, "source": path, "kind": "edit", "region": region,
                     "edit": edit, "offset": offset, "grid": grid, "valid_vdb": valid}, body))
    for scene, edit in [("offset_plume", "renamed density"), ("shelf_plume", "no density")]:
        _, data, lay = files[(scene, 12)]
        g = next(g for g in lay["grids"] if g["name"] == "density")
        if edit == "renamed density":  # same length, in place: "density" -> "dansity"
            body = data[:g["name_at"] + 5] + b"a" + data[g["name_at"] + 6:]
        else:  # a structurally valid file whose density grid is called "unused_grid"
            body = rename_grid(data, lay, "density", b"unused_grid")
            if "density" in [h["name"] for h in parse_vdb(body)["grids"]]:
                sys.exit("corrupt_corpus.py: the no-density edit left a density grid")
        add(scene, "descriptor", edit, body, offset=g["name_at"] + (5 if edit[0] == "r" else 0),
            grid="density")
    size = len(files[("small_fire", 12)][1])
    add("small_fire", "header", "empty file", b"")
    add("two_colours", "header", "random bytes", bytes(rng.getrandbits(8) for _ in range(size)))
    add("offset_plume", "header", "text file",
        b"This is not an OpenVDB file.\nIt is plain text, saved with a .vdb name.\n" * 40)
    add("small_fire", "data", "valid VDB of frame 1", files[("small_fire", 1)][1], valid=True)
    return out


def stratified(cases, k, rng):
    """k cases: one per (kind, region) stratum in a first pass that covers every region and
    kind within five picks, then round-robin over the strata; corpus order kept."""
    strata = {}
    for i, (c, _) in enumerate(cases):
        strata.setdefault((c["kind"], c["region"]), []).append(i)
    for members in strata.values():
        rng.shuffle(members)
    first = [("flip", "header"), ("truncate", "data"), ("edit", "descriptor"),
             ("flip", "grid-meta"), ("flip", "topology")]
    order = [s for s in first if s in strata] + sorted(s for s in strata if s not in first)
    picked = []
    while len(picked) < min(k, len(cases)):
        for s in order:
            if strata[s] and len(picked) < k:
                picked.append(strata[s].pop())
    return [cases[i] for i in sorted(picked)]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--shared", default="/work/shared/data")
    ap.add_argument("--out", required=True)
    ap.add_argument("--count", type=int, default=240)
    ap.add_argument("--seed", type=int, default=17)
    ap.add_argument("--subset", type=int)
    a = ap.parse_args()
    rng = random.Random(a.seed)
    files = load_all(a.shared)
    cases = make_cases(files, a.count, rng)
    width = max(3, len(str(len(cases))))
    for i, (c, _) in enumerate(cases):
        c["name"] = f"{i:0{width}d}_{c['scene']}_{c['region']}_{c['kind']}"
        c["file"] = c["name"] + ".vdb"
    if a.subset is not None:
        cases = stratified(cases, a.subset, random.Random(a.seed + 1))
    os.makedirs(a.out, exist_ok=True)
    for c, body in cases:
        with open(os.path.join(a.out, c["file"]), "wb") as f:
            f.write(body)
    manifest = [dict(sorted(c.items())) for c, _ in cases]
    with open(os.path.join(a.out, "manifest.json"), "w") as f:
        json.dump(manifest, f, indent=1)
    tally = collections.Counter(f"{c['kind']}/{c['region']}" for c in manifest)
    print(f"wrote {len(manifest)} cases to {a.out}: " +
          ", ".join(f"{k} {v}" for k, v in sorted(tally.items())))


if __name__ == "__main__":
    main()
