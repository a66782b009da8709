"""The OBJ reader on files from strangers: every index, number and named file checked.

Tiny hand-written files with exact outcomes: the index rules (1..n or -1..-n,
vt and vn in range), the line a refusal names, NaN/inf refused or dropped,
material libraries and their images opened only inside the model's folder,
many usemtl switches, and writes that leave no half file.
"""

from __future__ import annotations

import os
import warnings

import numpy as np
import pytest

import pvtexmap
from pvtexmap import FileFormatError, objfile
from pvtexmap.fileaccess import OutsideReferenceWarning
from pvtexmap.imagedata import write_image

TRIANGLE = "v 0 0 0\nv 1 0 0\nv 0 1 0\n"
RED = (1.0, 0.0, 0.0, 1.0)
WHITE = (1.0, 1.0, 1.0, 1.0)


def refusal(tmp_path, text, **keywords):
    """The FileFormatError reading ``text`` as an OBJ raises."""
    path = tmp_path / "bad.obj"
    path.write_bytes(text.encode() if isinstance(text, str) else text)
    with pytest.raises(FileFormatError) as info:
        pvtexmap.read(path, **keywords)
    assert info.value.path == str(path)
    return info.value


@pytest.mark.parametrize("text, element, problem", [
    (TRIANGLE + "f 1 2 0\n", "line 4", "the face corner '0' has the vertex index 0"),
    (TRIANGLE + "vt 0 0\nf 1/0 2/1 3/1\n", "line 5",
     "the face corner '1/0' has the texture coordinate index 0"),
    (TRIANGLE + "vn 0 0 1\nf 1//1 2//0 3//1\n", "line 5",
     "the face corner '2//0' has the normal index 0"),
    (TRIANGLE + "f 1 2 -4\n", "line 4",
     "the face corner '-4' refers to vertex -4, but only 3 v lines come before it"),
    # -1 is the last line before the face, not the last of the file
    ("v 0 0 0\nv 1 0 0\nf 1 2 -3\nv 0 1 0\n", "line 3",
     "refers to vertex -3, but only 2 v lines come before it"),
    (TRIANGLE + "vt 0 0\nf 1/-2 2/-1 3/-1\n", "line 5",
     "refers to texture coordinate -2, but only 1 vt lines come before it"),
    (TRIANGLE + "vt 0 0\nf 1/1 2/2 3/1\n", "line 5",
     "the face corner '2/2' refers to texture coordinate 2, but the file has 1 vt lines"),
    (TRIANGLE + "vn 0 0 1\nf 1//1 2//1 3//2\n", "line 5",
     "refers to normal 2, but the file has 1 vn lines"),
    (TRIANGLE + "f 1 2 3\nf 1 2 4\n", "line 5", "refers to vertex 4, but the file has 3 v"),
    (TRIANGLE + "f 1 2 99999999999999999999\n", "line 4", "is not v[/vt][/vn] indices"),
    (TRIANGLE + "f 1/// 2 3\n", "line 4", "the face corner '1///' is not v[/vt][/vn]"),
    (TRIANGLE + "f /1 2 3\n", "line 4", "the face corner '/1' has no vertex index"),
    ("v 0 0 0\nv 0 zero 0\nf 1 1 1\n", "line 2", "the v line '0 zero 0' is not numbers"),
])
def test_indices_and_numbers_are_refused_naming_the_line(tmp_path, text, element, problem):
    error = refusal(tmp_path, text)
    assert error.element == element
    assert problem in error.problem
    assert str(error).startswith(f"cannot read {error.path!r}: {element}: ")


def test_a_forward_reference_in_range_still_reads(tmp_path):
    path = tmp_path / "forward.obj"
    path.write_text("v 0 0 0\nf 1 2 3\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n")
    mesh, _ = pvtexmap.read(path)
    assert mesh.faces.tolist() == [3, 0, 1, 2, 3, 0, 1, 2]


def test_the_line_counts_comments_blank_crlf_and_continued_lines(tmp_path):
    text = "# a comment\r\n\r\nv 0 0 \\\r\n 0\r\nv 1 0 0\r\nv 0 1 0\r\n\r\nf 1 2 \\\n 3 4\r\n"
    # the face's statement starts on line 8 (line 3 continues onto line 4)
    error = refusal(tmp_path, text)
    assert (error.element, error.problem) == (
        "line 8", "the face corner '4' refers to vertex 4, but the file has 3 v lines")


@pytest.mark.parametrize("line, number", [
    ("v nan 0 0", 4), ("v 0 -inf 0", 4), ("v 0 0 1e400", 4), ("vt 0.5 nan", 4),
    ("vt 1e39 0", 4),  # past float32, as texture coordinates are stored
    ("vn 0 0 inf", 4), ("vn -3.5e38 0 1", 4),
])
def test_nonfinite_numbers_are_refused_naming_the_line(tmp_path, line, number):
    error = refusal(tmp_path, TRIANGLE + line + "\nf 1 2 3\n")
    assert error.element == f"line {number}"
    assert f"the {line.split()[0]} line {' '.join(line.split()[1:])!r} has a number" in str(error)
    assert "drop_nonfinite=True" in str(error)


def test_a_large_finite_position_is_kept(tmp_path):
    path = tmp_path / "big.obj"
    path.write_text("v 0 0 0\nv 1e300 0 0\nv 0 1 0\nf 1 2 3\n")
    mesh, _ = pvtexmap.read(path)
    assert mesh.points[1].tolist() == [1e300, 0, 0]


def test_drop_nonfinite_drops_the_faces_and_the_bad_vertices(tmp_path):
    path = tmp_path / "holes.obj"
    path.write_text("v 0 0 0\nv nan 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n"
                    "vt 0 0\nvt 1e39 0\nvn 0 0 1\nvn 0 inf 1\n"
                    "f 1/1/1 3/1/1 4/1/1\n"  # kept
                    "f 2/1/1 3/1/1 4/1/1\n"  # v 2 is NaN
                    "f 3/2/1 5/1/1 4/1/1\n"  # vt 2 is past float32
                    "f 3/1/2 5/1/1 4/1/1\n"  # vn 2 is inf
                    "f 3/1/1 5/1/1 4/1/1\n")  # kept
    with pytest.warns(UserWarning, match=r"dropped 3 of 5 faces"):
        mesh, _ = pvtexmap.read(path, drop_nonfinite=True)
    assert mesh.points.tolist() == [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]]
    assert mesh["vtkOriginalPointIds"].tolist() == [0, 2, 3, 4]
    assert mesh.faces.tolist() == [3, 0, 1, 2, 3, 1, 3, 2]
    assert mesh.point_data["Normals"].tolist() == [[0, 0, 1]] * 4
    assert np.isfinite(mesh.active_texture_coordinates).all()


def test_drop_nonfinite_with_every_face_bad_is_refused(tmp_path):
    with pytest.warns(UserWarning, match="dropped 1 of 1 faces"):
        error = refusal(tmp_path, "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2\n",
                        drop_nonfinite=True)
    assert error.problem == "it has no faces of 3 corners or more without a NaN or infinity"


@pytest.mark.parametrize("text", [
    b"", b"\n\n\n", bytes(range(256)) * 64, b"\xff\xfe" + "f 1 2 3\n".encode("utf-16-le"),
    TRIANGLE.encode(), b"v " + b"9" * 100_000 + b" 0 0\n", b"f" + b" " * 10**6 + b"\n",
    b"usemtl " + b"\xff" * 1000 + b"\n", b"v 0 0 0\\", b"\\\n" * 1000,
])
def test_garbage_is_a_file_format_error(tmp_path, text):
    error = refusal(tmp_path, text)
    assert error.problem in ("it has no faces (f lines)", "it has no faces of 3 corners or "
                             "more") or error.element.startswith("line ")
    assert len(str(error)) < 400  # a huge line is quoted in part


def test_a_face_of_as_many_corners_as_the_limit_reads_and_one_more_is_refused(tmp_path):
    path = tmp_path / "fan.obj"
    corners = objfile.MAX_FACE_CORNERS
    path.write_text(TRIANGLE + "f " + "1 2 3 " * (corners // 3) + "1 " * (corners % 3) + "\n")
    mesh, _ = pvtexmap.read(path)
    assert mesh.n_cells == 1 and mesh.faces[0] == corners
    assert mesh.faces[1:7].tolist() == [0, 1, 2, 0, 1, 2]
    path.write_text(TRIANGLE + "f " + "1 2 3 " * 333_334 + "\n")  # a million corners
    with pytest.raises(FileFormatError, match="it has 1000002 corners"):
        pvtexmap.read(path)


def test_many_usemtl_switches_keep_the_order_of_first_use(tmp_path):
    (tmp_path / "m.mtl").write_text("newmtl b\nKd 0 0 1\nnewmtl a\nKd 1 0 0\n")
    path = tmp_path / "switch.obj"
    faces = "".join(f"usemtl {name}\nf 1 2 3\n" for name in ["d", "a", "d", "b", "c"] * 1000)
    path.write_text("mtllib m.mtl\n" + TRIANGLE + "f 1 2 3\nusemtl unused\nusemtl c\n" + faces)
    mesh, materials = pvtexmap.read(path)
    # the libraries' order first (b, a), then the undefined ones as their first faces come
    assert [m.name for m in materials] == ["b", "a", "default", "d", "c"]
    assert [m.base_color for m in materials[:3]] == [(0, 0, 1, 1), RED, WHITE]
    assert mesh.cell_data["Material Ids"].tolist() == [2] + [3, 1, 3, 0, 4] * 1000


def test_a_continued_usemtl_name_is_the_same_material(tmp_path):
    path = tmp_path / "continued.obj"
    path.write_text(TRIANGLE + "usemtl long\\\nname\nf 1 2 3\nusemtl long name\nf 1 2 3\n")
    mesh, materials = pvtexmap.read(path)
    assert [m.name for m in materials] == ["long name"] and mesh.n_cells == 2


def write_model(folder, mtllib, *, mtl_folder=None, mtl="newmtl m\nKd 1 0 0\n"):
    """model.obj naming ``mtllib``, and the MTL text in ``mtl_folder`` (as m.mtl)."""
    folder.mkdir(exist_ok=True)
    if mtl_folder is not None:
        mtl_folder.mkdir(parents=True, exist_ok=True)
        (mtl_folder / "m.mtl").write_text(mtl)
    path = folder / "model.obj"
    path.write_text(f"mtllib {mtllib}\n{TRIANGLE}vt 0 0\nvt 1 0\nvt 0 1\nusemtl m\n"
                    "f 1/1 2/2 3/3\n")
    return path


PIXELS = np.arange(2 * 3 * 3, dtype=np.uint8).reshape(2, 3, 3)


def test_an_mtl_in_a_subfolder_reads_with_images_beside_it_and_above_it(tmp_path):
    model = tmp_path / "model"
    path = write_model(model, "materials/m.mtl", mtl_folder=model / "materials",
                       mtl="newmtl m\nKd 1 0 0\nmap_Kd tex.png\nnorm ../normal.png\n")
    write_image(PIXELS, model / "materials" / "tex.png")
    write_image(PIXELS[::-1], model / "normal.png")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        _, (material,) = pvtexmap.read(path)
    assert material.base_color == RED
    assert np.array_equal(material.texture, PIXELS)
    assert np.array_equal(material.normal_map, PIXELS[::-1])


@pytest.mark.parametrize("reference", [
    "C:\\Users\\artist\\Desktop\\m.mtl", "/home/artist/m.mtl", "\\\\server\\share\\m.mtl",
])
def test_an_absolute_mtllib_is_found_by_its_name_in_the_folder(tmp_path, reference):
    path = write_model(tmp_path / "model", reference, mtl_folder=tmp_path / "model")
    _, (material,) = pvtexmap.read(path)
    assert material.base_color == RED


def test_a_library_named_many_ways_is_read_once(tmp_path, monkeypatch):
    names = "m.mtl ./m.mtl sub/../m.mtl /elsewhere/m.mtl C:\\artist\\m.mtl"
    path = write_model(tmp_path, f"{names}\nmtllib m.mtl", mtl_folder=tmp_path)
    (tmp_path / "sub").mkdir()
    read = []
    monkeypatch.setattr(objfile, "_read_mtl", lambda *args: read.append(args[0]) or [])
    pvtexmap.read(path)
    assert read == [tmp_path.resolve() / "m.mtl"]


def test_an_mtllib_outside_the_folder_is_refused_with_a_warning(tmp_path):
    path = write_model(tmp_path / "model", "../m.mtl", mtl_folder=tmp_path)
    with pytest.warns(OutsideReferenceWarning, match=r"material library '\.\./m\.mtl'"):
        _, (material,) = pvtexmap.read(path)
    assert material.base_color == WHITE  # not the outside library's red
    # a search path the caller gives is inside
    _, (material,) = pvtexmap.read(path, search_paths=[tmp_path])
    assert material.base_color == RED


def test_an_mtllib_symlink_out_of_the_folder_is_refused(tmp_path):
    path = write_model(tmp_path / "model", "link.mtl", mtl_folder=tmp_path / "outside")
    os.symlink(tmp_path / "outside" / "m.mtl", tmp_path / "model" / "link.mtl")
    with pytest.warns(OutsideReferenceWarning, match="'link.mtl'"):
        _, (material,) = pvtexmap.read(path)
    assert material.base_color == WHITE
    _, (material,) = pvtexmap.read(path, allow_outside=True)
    assert material.base_color == RED


@pytest.mark.parametrize("reference", ["../secret.png", "/etc/passwd", "link.png"])
def test_an_mtl_image_outside_the_folder_is_refused(tmp_path, reference):
    model = tmp_path / "model"
    path = write_model(model, "m.mtl", mtl_folder=model,
                       mtl=f"newmtl m\nKd 1 0 0\nmap_Kd {reference}\n")
    write_image(PIXELS, tmp_path / "secret.png")
    os.symlink(tmp_path / "secret.png", model / "link.png")
    with pytest.warns(OutsideReferenceWarning, match=f"texture {reference!r}"):
        _, (material,) = pvtexmap.read(path)
    assert material.texture is None and material.base_color == RED


def test_an_image_in_a_subfolder_mtl_may_not_climb_out(tmp_path):
    model = tmp_path / "model"
    path = write_model(model, "sub/m.mtl", mtl_folder=model / "sub",
                       mtl="newmtl m\nmap_Kd ../../secret.png\n")
    write_image(PIXELS, tmp_path / "secret.png")
    with pytest.warns(OutsideReferenceWarning, match="texture '../../secret.png'"):
        _, (material,) = pvtexmap.read(path)
    assert material.texture is None


def test_max_pixels_reaches_the_mtl_images(tmp_path):
    path = write_model(tmp_path, "m.mtl", mtl_folder=tmp_path,
                       mtl="newmtl m\nmap_Kd tex.png\n")
    write_image(PIXELS, tmp_path / "tex.png")
    assert pvtexmap.read(path, max_pixels=6).materials[0].texture.shape == (2, 3, 3)
    with pytest.warns(UserWarning, match="goes without it"):
        _, (material,) = pvtexmap.read(path, max_pixels=5)
    assert material.texture is None


@pytest.mark.parametrize("line", ["Kd nan 0 0", "Kd 1 inf 0", "d nan", "Tr x",
                                  "map_Bump -bm nan normal.png", "map_Bump -bm x normal.png"])
def test_bad_mtl_numbers_are_warned_about_and_skipped(tmp_path, line):
    path = write_model(tmp_path, "m.mtl", mtl_folder=tmp_path,
                       mtl=f"newmtl m\nKd 1 0 0\n{line}\n")
    with pytest.warns(UserWarning, match=f"cannot read {line!r}"):
        _, (material,) = pvtexmap.read(path)
    assert material.base_color == RED and material.normal_scale == 1.0


def test_the_reader_needs_a_folder():
    with pytest.raises(TypeError, match="folder"):
        objfile.read("x.obj", max_pixels=1)


def test_a_failed_write_leaves_the_files_as_they_were(tmp_path, monkeypatch):
    mesh = pvtexmap.read(write_model(tmp_path, "m.mtl", mtl_folder=tmp_path)).mesh
    out = tmp_path / "out.obj"
    out.write_bytes(b"old obj")
    (tmp_path / "out.mtl").write_bytes(b"old mtl")

    def broken(file, *_):
        file.write(b"v 0 0 0\n")
        raise OSError("disk full")

    monkeypatch.setattr(objfile, "_write_rows", broken)
    with pytest.raises(OSError, match="disk full"):
        pvtexmap.save((mesh, [pvtexmap.textured.Material("m")]), out)
    assert out.read_bytes() == b"old obj"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.mtl", "model.obj", "out.mtl",
                                                          "out.obj"]


def test_writing_over_the_file_just_read_works(tmp_path):
    path = write_model(tmp_path, "m.mtl", mtl_folder=tmp_path)
    pvtexmap.save(pvtexmap.read(path), path)
    mesh, (material,) = pvtexmap.read(path)
    assert mesh.points.tolist() == [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
    assert material.base_color == RED and (tmp_path / "model.mtl").is_file()


def test_running_out_of_memory_is_a_file_format_error(tmp_path, monkeypatch):
    def exhausted(text):
        raise MemoryError

    monkeypatch.setattr(objfile._kernels, "scan_obj", exhausted)
    error = refusal(tmp_path, TRIANGLE + "f 1 2 3\n")
    assert error.problem == "it is too large (32 bytes) for the memory available"


def test_an_image_many_materials_name_is_decoded_once(tmp_path, monkeypatch):
    mtl = "".join(f"newmtl m{i}\nmap_Kd tex.png\nnorm ./tex.png\n" for i in range(50))
    path = write_model(tmp_path, "m.mtl", mtl_folder=tmp_path, mtl=mtl)
    path.write_text(path.read_text() + "".join(f"usemtl m{i}\nf 1 2 3\n" for i in range(50)))
    write_image(PIXELS, tmp_path / "tex.png")
    decodes = []
    monkeypatch.setattr(objfile, "decode_image", lambda *a, **k: decodes.append(a) or PIXELS)
    _, materials = pvtexmap.read(path)
    assert len(decodes) == 1 and len(materials) == 51  # m and m0 ... m49
    assert all(m.texture is PIXELS and m.normal_map is PIXELS for m in materials[:50])


def test_a_file_naming_too_many_libraries_reads_the_first(tmp_path, monkeypatch):
    monkeypatch.setattr(objfile, "MAX_LIBRARIES", 2)
    path = write_model(tmp_path, "x.mtl m.mtl\nmtllib m.mtl y.mtl", mtl_folder=tmp_path)
    (tmp_path / "y.mtl").write_text("newmtl m\nKd 0 1 0\n")
    read = []
    monkeypatch.setattr(objfile, "_read_mtl", lambda *args: read.append(args[0]) or [])
    with pytest.warns(UserWarning) as caught:
        pvtexmap.read(path)
    assert read == [tmp_path.resolve() / "m.mtl"]
    messages = [str(w.message) for w in caught]
    assert any(m.endswith("names 3 material libraries; only the first 2 are read")
               for m in messages)
    assert any("'x.mtl'" in m for m in messages) and not any("y.mtl" in m for m in messages)


def test_a_model_that_links_out_of_its_folder_is_refused(tmp_path):
    (tmp_path / "outside").mkdir()
    (tmp_path / "outside" / "real.obj").write_text(TRIANGLE + "f 1 2 3\n")
    (tmp_path / "model").mkdir()
    link = tmp_path / "model" / "model.obj"
    os.symlink(tmp_path / "outside" / "real.obj", link)
    with pytest.raises(FileFormatError, match="it is a link to .*real.obj', outside its folder"):
        pvtexmap.read(link)
    assert pvtexmap.read(link, allow_outside=True).mesh.n_cells == 1
    (tmp_path / "model" / "inside.obj").write_text(TRIANGLE + "f 1 2 3\n")
    os.symlink("inside.obj", tmp_path / "model" / "alias.obj")  # a link inside the folder reads
    assert pvtexmap.read(tmp_path / "model" / "alias.obj").mesh.n_cells == 1


def test_a_file_that_needs_more_memory_than_there_is_is_refused(tmp_path, monkeypatch):
    path = tmp_path / "m.obj"
    path.write_text(TRIANGLE + "f 1 2 3\n")

    def exhausted(*args, **kwargs):
        raise MemoryError

    monkeypatch.setattr(objfile, "read", exhausted)
    with pytest.raises(FileFormatError, match="needs more memory than this process can have"):
        pvtexmap.read(path)


def test_an_mtllib_name_with_spaces_is_read_whole_when_it_names_a_file(tmp_path):
    path = write_model(tmp_path, "my materials.mtl")
    (tmp_path / "my materials.mtl").write_text("newmtl m\nKd 1 0 0\n")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        _, (material,) = pvtexmap.read(path)
    assert material.base_color == RED
    # without such a file, the words are two libraries
    (tmp_path / "my materials.mtl").rename(tmp_path / "materials.mtl")
    (tmp_path / "my").write_text("newmtl m\nKd 0 1 0\n")
    _, (material,) = pvtexmap.read(path)
    assert material.base_color == (0.0, 1.0, 0.0, 1.0)  # the first library's m wins


def test_a_face_of_more_corners_than_the_limit_is_refused(tmp_path, monkeypatch):
    monkeypatch.setattr(objfile, "MAX_FACE_CORNERS", 4)
    path = tmp_path / "m.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 2 0\nf 1 2 3 4\nf 1 2 3 4 5\n")
    with pytest.raises(FileFormatError, match="f statement 2: it has 5 corners; pvtexmap reads "
                       r"faces of at most 4 \(triangulate the file first\)"):
        pvtexmap.read(path)
    path.write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n")
    assert pvtexmap.read(path).mesh.n_cells == 1


def test_a_save_that_runs_out_of_memory_says_so_and_leaves_nothing(tmp_path, monkeypatch):
    mesh, materials = pvtexmap.read(write_model(tmp_path, "m.mtl", mtl_folder=tmp_path))

    def exhausted(*args, **kwargs):
        raise MemoryError

    monkeypatch.setattr(objfile, "_write_rows", exhausted)
    with pytest.raises(ValueError, match="needs more memory to write than this process can "
                       "have"):
        pvtexmap.save((mesh, materials), tmp_path / "out.obj")
    assert not (tmp_path / "out.obj").exists()
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".part")]
