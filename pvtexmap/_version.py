"""The one place the version is written: pyproject.toml reads it from here when the
package is built, and pvtexmap, the glTF writer and the ParaView plugin import it."""

__version__ = "0.1.0"
