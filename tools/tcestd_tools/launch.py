#!/usr/bin/python3
"""The launcher of every tool: tools/NAME is a link to this file and runs main() of this
package's module NAME (dashes as underscores), whose docstring is the usage."""
import importlib
import os
import sys

sys.dont_write_bytecode = True  # nothing written into the source tree
sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.realpath(__file__))))
name = os.path.basename(sys.argv[0]).replace("-", "_")
sys.exit(importlib.import_module("tcestd_tools." + name).main())
