# Reference behaviour: BFS on the maximum-ink-overlap spanning tree, root drawn among patches
# with 10-67 % ink.
name: bfs_mst
seed: 0
