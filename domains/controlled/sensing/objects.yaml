# mmt object library: the objects mmt-controlled can detect and track (--object NAME).
# dimensions: full edge lengths, m (any order; sorted longest → shortest on load, the box frame's x → z)
# mass: kg · friction: Coulomb coefficient · restitution: [0, 1]
# model: box (the primitive with these edges) or {mesh: PATH} — a .pcd, .ply or .obj sampled into the model
#        cloud; relative paths are relative to this file.
# The YCB edges are the PCA bounding boxes of the YCB "google_16k" meshes (../shared/data/ycb-box-meshes; the
# meshes are not part of this repository), masses from the YCB object set's published list.
objects:
  - name: box-21x9x6
    dimensions: [0.21, 0.09, 0.06]
    mass: 0.30
    friction: 0.5
    restitution: 0.1
    model: box
  - name: ycb-cracker-box
    dimensions: [0.214, 0.163, 0.072]
    mass: 0.411
    friction: 0.5
    restitution: 0.1
    model: box
  - name: ycb-sugar-box
    dimensions: [0.177, 0.096, 0.045]
    mass: 0.514
    friction: 0.5
    restitution: 0.1
    model: box
  - name: ycb-gelatin-box
    dimensions: [0.090, 0.074, 0.030]
    mass: 0.097
    friction: 0.5
    restitution: 0.1
    model: box
