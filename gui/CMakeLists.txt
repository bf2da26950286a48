# The annotation GUI (vklabel-annotate) lands with its issue; the core never depends on it.
