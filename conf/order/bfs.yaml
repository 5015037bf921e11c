# Paper Sec. 3.3: BFS over the overlap graph from a random root in each component.
name: bfs
seed: 0
