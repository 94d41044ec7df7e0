"""luxwarp: a renderer for LuxRender 0.8 scene files."""
