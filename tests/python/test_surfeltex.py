"""The Python module against the CLI: the same bytes for the same options, PLY files that an
independent reader (below, numpy only) reads with every field the SFL output holds, a PLY
that maps again with its stored parameterization, and bad input raised as exceptions that
name the file."""

import json
import os
import shutil
import signal
import subprocess

import numpy as np
import pytest

import surfeltex

SURFELTEX = os.environ["SURFELTEX_EXE"]
DATA = os.environ["SURFELTEX_DATA_DIR"]
TEST_DATA = os.environ["SURFELTEX_TEST_DATA_DIR"]
STAR = os.path.join(DATA, "models", "star.sfl")
EARTH = os.path.join(DATA, "textures", "earth.jpg")
GRID = os.path.join(DATA, "textures", "uv_grid_numbered.png")


def cli(*args):
    subprocess.run([SURFELTEX, *args, "-q"], check=True)


# A reference PLY reader, independent of the library's: header by the PLY specification,
# binary data through a numpy record dtype, ASCII data column by column.
PLY_TYPES = {"char": "i1", "uchar": "u1", "short": "i2", "ushort": "u2", "int": "i4", "uint": "u4",
             "float": "f4", "double": "f8", "int8": "i1", "uint8": "u1", "int16": "i2",
             "uint16": "u2", "int32": "i4", "uint32": "u4", "float32": "f4", "float64": "f8"}


def read_ply_reference(path):
    data = open(path, "rb").read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    lines = data[:end].decode("ascii").splitlines()
    assert lines[0] == "ply"
    encoding = lines[1].split()[1]
    properties, comments, count = [], [], None
    for line in lines[2:-1]:
        words = line.split()
        if words[0] == "comment":
            comments.append(line[len("comment "):])
        elif words[0] == "element":
            assert words[1] == "vertex" and count is None
            count = int(words[2])
        elif words[0] == "property":
            properties.append((words[2], PLY_TYPES[words[1]]))
    if encoding == "binary_little_endian":
        dtype = np.dtype([(name, "<" + t) for name, t in properties])
        assert len(data) == end + count * dtype.itemsize
        records = np.frombuffer(data, dtype=dtype, count=count, offset=end)
        columns = {name: records[name] for name, _ in properties}
    else:
        assert encoding == "ascii"
        rows = [row.split() for row in data[end:].decode("ascii").splitlines()]
        assert len(rows) == count and all(len(r) == len(properties) for r in rows)
        columns = {name: np.array([r[k] for r in rows]).astype(np.float64).astype(t)
                   for k, (name, t) in enumerate(properties)}
    return columns, comments


def expect_fields_equal(columns, comments, cloud):
    """Every PLY field equals the cloud's (read from the SFL output), exactly."""
    for k, axis in enumerate("xyz"):
        assert np.array_equal(columns[axis].astype(np.float64), cloud.positions[:, k])
        assert np.array_equal(columns["n" + axis].astype(np.float64), cloud.normals[:, k])
    assert np.array_equal(columns["radius"].astype(np.float64), cloud.radii)
    rgba = np.stack([columns[c] for c in ("red", "green", "blue", "alpha")], axis=1)
    assert np.array_equal(rgba, cloud.colours)
    assert np.array_equal(np.stack([columns["texture_u"], columns["texture_v"]], 1).astype(np.float64), cloud.uv)
    assert np.array_equal(np.stack([columns["theta"], columns["phi"]], 1).astype(np.float64), cloud.theta_phi)
    assert np.array_equal(columns["sfl_flags"], cloud.flags)
    assert np.array_equal(columns["texture_id"], (cloud.flags >> 28) & 7)
    assert "texture 0 earth.jpg" in comments


@pytest.fixture(scope="module")
def outputs(tmp_path_factory):
    """The CLI's outputs of `run` on the star: SFL, PLY binary and ASCII."""
    d = tmp_path_factory.mktemp("cli")
    for name, extra in (("star.sfl", []), ("star.ply", []), ("star_ascii.ply", ["--ascii"])):
        cli("run", STAR, "--texture", "0=" + EARTH, "-o", str(d / name), *extra)
    return d


def test_the_one_liner_writes_the_bytes_of_the_cli(tmp_path):
    c = surfeltex.read(STAR)
    p = surfeltex.parameterize(c)
    m = surfeltex.map_textures(c, p, textures={0: EARTH})
    surfeltex.write(str(tmp_path / "star.ply"), m)
    cli("run", STAR, "--texture", "0=" + EARTH, "-o", str(tmp_path / "cli.ply"))
    assert (tmp_path / "star.ply").read_bytes() == (tmp_path / "cli.ply").read_bytes()
    surfeltex.write(str(tmp_path / "star.sfl"), m)
    cli("run", STAR, "--texture", "0=" + EARTH, "-o", str(tmp_path / "cli.sfl"))
    assert (tmp_path / "star.sfl").read_bytes() == (tmp_path / "cli.sfl").read_bytes()


@pytest.mark.parametrize("name", ["star.ply", "star_ascii.ply"])
def test_an_independent_reader_reads_every_field_of_the_sfl(outputs, name):
    columns, comments = read_ply_reference(outputs / name)
    expect_fields_equal(columns, comments, surfeltex.read(str(outputs / "star.sfl")))


def test_the_module_reads_back_what_it_wrote(outputs, tmp_path):
    cloud = surfeltex.read(str(outputs / "star.ply"))
    for ascii in (False, True):
        surfeltex.write(str(tmp_path / "again.ply"), cloud, ascii=ascii)
        columns, comments = read_ply_reference(tmp_path / "again.ply")
        expect_fields_equal(columns, comments, surfeltex.read(str(outputs / "star.sfl")))
    assert cloud.textures == ["earth.jpg"]


def test_map_on_the_ply_reuses_its_parameterization(outputs, tmp_path):
    stats = tmp_path / "stats.json"
    cli("map", str(outputs / "star.ply"), "--texture", "0=" + GRID, "-o", str(tmp_path / "grid.ply"),
        "--stats", str(stats))
    assert json.loads(stats.read_text())["inputs"][0]["parameterization"]["reused"] is True
    cli("map", str(outputs / "star.sfl"), "--texture", "0=" + GRID, "-o", str(tmp_path / "grid.sfl"))
    from_ply = read_ply_reference(tmp_path / "grid.ply")[0]
    from_sfl = surfeltex.read(str(tmp_path / "grid.sfl"))
    rgb = np.stack([from_ply[c] for c in ("red", "green", "blue")], axis=1)
    assert np.array_equal(rgb, from_sfl.colours[:, :3])
    assert not np.array_equal(rgb, read_ply_reference(outputs / "star.ply")[0]["red"][:, None].repeat(3, 1))
    # Mapping the PLY and mapping the SFL give the same file, field for field.
    cli("map", str(tmp_path / "grid.sfl"), "--texture", "0=" + GRID, "-o", str(tmp_path / "grid_from_sfl.ply"))
    assert (tmp_path / "grid.ply").read_bytes() == (tmp_path / "grid_from_sfl.ply").read_bytes()


def test_numpy_points_in_textured_ply_out(tmp_path):
    rng = np.random.default_rng(7)
    points = rng.normal(size=(1500, 3))
    points /= np.linalg.norm(points, axis=1, keepdims=True)
    cloud = surfeltex.Cloud(points, normals=points)
    assert len(cloud) == 1500 and np.allclose(cloud.positions, points, atol=1e-6)
    param = surfeltex.parameterize(cloud, first_evolution="none", projection="radial", center=[0, 0, 0])
    assert param.directions.shape == (1500, 3) and param.projection == "radial"
    mapped = surfeltex.map_textures(cloud, param, textures={0: EARTH})
    surfeltex.write(str(tmp_path / "ball.ply"), mapped)
    columns, comments = read_ply_reference(tmp_path / "ball.ply")
    assert len(columns["x"]) == 1500 and columns["red"].std() > 0
    # On a unit sphere the radial map's theta is the polar angle of the point itself.
    theta = np.arccos(np.clip(points[:, 2], -1, 1))
    assert np.allclose(mapped.theta_phi[:, 0], theta, atol=1e-4)
    image = surfeltex.render(mapped, view="front", size="64x48")
    assert image.shape == (48, 64, 3) and image.dtype == np.float32
    assert (image < 0.99).any(axis=2).sum() > 500  # the ball covers the middle of the image
    report = surfeltex.quality(mapped)
    assert report["folded"] == 0 and report["mapped"] == 1500


def test_choices_come_from_the_library_tables():
    assert "radial" in surfeltex.choices["projection"]
    assert "theta-phi" in surfeltex.choices["layout"]
    assert surfeltex.choices["format"] == ["auto", "sfl", "ply"]


def test_bad_input_raises_exceptions_naming_the_file(tmp_path):
    truncated = tmp_path / "truncated.sfl"
    truncated.write_bytes(open(STAR, "rb").read()[:1000])
    with pytest.raises(surfeltex.BadInputError) as e:
        surfeltex.read(str(truncated))
    assert e.value.file == str(truncated) and str(truncated) in str(e.value)

    with pytest.raises(surfeltex.BadInputError) as e:
        surfeltex.read(str(tmp_path / "missing.sfl"))
    assert "missing.sfl" in str(e.value)

    shutil.copy(STAR, tmp_path / "star.sfl")
    cloud = surfeltex.read(str(tmp_path / "star.sfl"))
    with pytest.raises(surfeltex.UsageError) as e:
        surfeltex.parameterize(cloud, projection="cubist")
    assert "cubist" in str(e.value) and "radial" in str(e.value)
    with pytest.raises(ValueError):
        surfeltex.parameterize(cloud, no_such_option=1)
    with pytest.raises(surfeltex.BadInputError, match="no stored parameterization"):
        surfeltex.map_textures(cloud, textures={0: EARTH})
    with pytest.raises(surfeltex.BadInputError, match="nothing.png"):
        surfeltex.map_textures(cloud, surfeltex.parameterize(cloud), textures={0: str(tmp_path / "nothing.png")})


def test_truncated_and_hostile_ply_files_raise(outputs, tmp_path):
    data = (outputs / "star.ply").read_bytes()
    header_end = data.index(b"end_header\n") + 11
    cases = {
        "short.ply": data[:-5],
        "header.ply": data[:header_end - 20],
        "huge.ply": data.replace(b"element vertex ", b"element vertex 99999999999", 1),
        "garbage.ply": data[:header_end] + b"\xff" * 7,
    }
    for name, content in cases.items():
        path = tmp_path / name
        path.write_bytes(content)
        with pytest.raises(surfeltex.BadInputError) as e:
            surfeltex.read(str(path))
        assert e.value.file == str(path), name


def test_progress_callback_and_interrupt():
    cloud = surfeltex.read(STAR)
    stages = []
    surfeltex.parameterize(cloud, progress=lambda stage, percent: stages.append(stage))
    assert stages, "the callback was never called"

    def interrupt(stage, percent):
        os.kill(os.getpid(), signal.SIGINT)

    with pytest.raises(KeyboardInterrupt):
        surfeltex.parameterize(cloud, progress=interrupt)

    def fail(stage, percent):
        raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        surfeltex.parameterize(cloud, progress=fail)


def huge_png_header(width, height):
    """A valid PNG signature and IHDR chunk declaring width x height RGB, then no pixels."""
    import struct
    import zlib
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    chunk = struct.pack(">I", len(ihdr)) + b"IHDR" + ihdr + struct.pack(">I", zlib.crc32(b"IHDR" + ihdr))
    return b"\x89PNG\r\n\x1a\n" + chunk


def torus(around=108, across=38):
    """Points and outward normals on a torus (major radius 1, minor 0.35), on a staggered grid
    about as fine around the tube as along it."""
    u, v = np.meshgrid(2 * np.pi * (np.arange(across) + 0.5) / across,
                       2 * np.pi * (np.arange(around) + 0.5) / around, indexing="ij")
    u = (u + np.pi / across * (np.arange(around) % 2)[None, :]).ravel()
    v = v.ravel()
    normals = np.stack([np.cos(v) * np.cos(u), np.sin(v) * np.cos(u), np.sin(u)], axis=1)
    centres = np.stack([np.cos(v), np.sin(v), np.zeros_like(v)], axis=1)
    return centres + 0.35 * normals, normals


def test_the_hostile_corpus_raises_through_the_module(tmp_path):
    """The reliability work's hostile inputs, through the module: each raises an exception that
    names the file (never blocks, never crashes the interpreter), and no output replaces a
    file that is not a regular one."""
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    for name in ("model.sfl", "model.ply", "model.xyzn", "model.off"):
        (tmp_path / name).symlink_to(fifo)
        with pytest.raises(surfeltex.BadInputError) as e:
            surfeltex.read(str(tmp_path / name))
        assert name in str(e.value), name
    (tmp_path / "zero.sfl").symlink_to("/dev/zero")
    with pytest.raises(surfeltex.BadInputError, match="zero.sfl"):
        surfeltex.read(str(tmp_path / "zero.sfl"))
    (tmp_path / "folder.sfl").mkdir()
    with pytest.raises(surfeltex.BadInputError, match="folder.sfl"):
        surfeltex.read(str(tmp_path / "folder.sfl"))
    bomb = tmp_path / "bomb.off"
    bomb.write_text("OFF\n1000000000 1000000000 0\n0 0 0\n")
    with pytest.raises(surfeltex.BadInputError, match="bomb.off"):
        surfeltex.read(str(bomb))

    cloud = surfeltex.read(STAR)
    param = surfeltex.parameterize(cloud)
    huge = tmp_path / "huge.png"
    huge.write_bytes(huge_png_header(100000, 100000))
    with pytest.raises(surfeltex.BadInputError, match="huge.png"):
        surfeltex.map_textures(cloud, param, textures={0: str(huge)})

    with pytest.raises(surfeltex.Error) as e:
        surfeltex.write(str(fifo), cloud)
    assert "fifo" in str(e.value)
    assert stat_is_fifo(fifo)

    points, normals = torus()
    with pytest.raises(surfeltex.BadInputError, match="genus 1"):
        surfeltex.parameterize(surfeltex.Cloud(points, normals=normals))


def stat_is_fifo(path):
    import stat
    return stat.S_ISFIFO(os.lstat(path).st_mode)
