"""libktx's reading of one KTX2 image, run in a process of its own.

:func:`pvtexmap.gltfcompress.ktx2_decode` starts this file as a script
(``python _ktx2_worker.py``), writes a KTX2 file's bytes to its stdin and reads
from its stdout the base level transcoded to 8-bit RGBA. libktx crashes the
process it runs in on some corrupt files (a byte changed here and there), and a
KTX2 image in a glTF file comes from strangers, so it never runs in the user's.
Only pyktx is imported: as a script, this file is not part of the package.

Exit status: 0 with the width and height (``<II``) and the pixels on stdout; 3
when libktx refused the data (its message on stderr); 4 when pyktx cannot be
imported.
"""

import os
import struct
import sys
import tempfile

REFUSED = 3
NO_PYKTX = 4


def main():
    try:
        import pyktx
    except ImportError as error:
        sys.stderr.write(str(error))
        return NO_PYKTX
    data = sys.stdin.buffer.read()
    # pyktx reads KTX2 from a named file only
    with tempfile.TemporaryDirectory(prefix="pvtexmap-ktx2-") as folder:
        path = os.path.join(folder, "image.ktx2")
        with open(path, "wb") as file:
            file.write(data)
        try:
            texture = pyktx.KtxTexture2.create_from_named_file(path)
            if texture.needs_transcoding:
                texture.transcode_basis(pyktx.KtxTranscodeFmt.RGBA32)
            offset, size = texture.image_offset(0, 0, 0), texture.image_size(0)
            base = bytes(texture.data()[offset:offset + size])
        except (pyktx.KtxError, pyktx.KtxVersionMismatchError) as error:
            sys.stderr.write(str(error))
            return REFUSED
    sys.stdout.buffer.write(struct.pack("<II", texture.base_width, texture.base_height))
    sys.stdout.buffer.write(base)
    return 0


if __name__ == "__main__":
    sys.exit(main())
