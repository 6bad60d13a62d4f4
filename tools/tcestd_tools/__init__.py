"""The tools of tools/ as one package: a module per tool (tools/NAME, a link to launch.py,
runs the module's main()), and the modules they share: common (the tree, numbers, the
binaries), scoring (the torque score) and yaml_keys (a configuration's keys by section path)."""
