"""The simulator on the host: worlds built from a config and stepped on the device, fixed-tree
test runs, and replay recording."""
