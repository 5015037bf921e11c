"""Classical baselines that SketchPatch is compared against (e.g. Image Analogies)."""
