"""Run by ParaView's pvpython or pvbatch (tests/test_paraview.py): the plugin's properties.

``pvbatch paraview_properties.py`` loads pvtexmap's ParaView plugin the way
the README says and prints, as one line of JSON, every pvtexmap proxy's
properties as a new proxy holds them:
``{proxy name: {property name: {"default": [...], "doc": "..."}}}``, an input
port's default being ``[]``. The tests compare it with the operation table.
"""

import json

from paraview import servermanager
from paraview.simple import LoadPlugin

import pvtexmap.paraview_plugin as plugin

LoadPlugin(plugin.__file__, remote=False, ns={})


def properties(proxy):
    """{name: {"default": values, "doc": text}} of a new proxy's properties."""
    shown = {}
    iterator = proxy.NewPropertyIterator()
    iterator.Begin()
    while not iterator.IsAtEnd():
        prop = iterator.GetProperty()
        documentation = prop.GetDocumentation()
        values = ([] if prop.IsA("vtkSMInputProperty") else
                  [prop.GetElement(i) for i in range(prop.GetNumberOfElements())])
        shown[iterator.GetKey()] = {
            "default": values,
            "doc": " ".join(documentation.GetDescription().split()) if documentation else ""}
        iterator.Next()
    return shown


def main():
    manager = servermanager.ProxyManager().SMProxyManager
    definitions = manager.GetProxyDefinitionManager()
    found = {}
    for group in ("filters", "writers"):
        names = definitions.NewSingleGroupIterator(group)
        names.GoToFirstItem()
        while not names.IsDoneWithTraversal():
            name = names.GetProxyName()
            if name.startswith("pvtexmap"):
                found[name] = properties(manager.NewProxy(group, name))
            names.GoToNextItem()
    print(json.dumps(found, sort_keys=True))


if __name__ == "__main__":
    main()
