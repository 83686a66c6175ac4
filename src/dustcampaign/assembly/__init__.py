"""The aggregates and the collision scene: the paper's builder and the aggregate file (`aggregate`),
relaxation on the engine (`relax`), the store's cache of built and relaxed aggregates (`cache`, above
both), the collision set-up (`scene`) and LIGGGHTS data files (`datafile`).

It may import the foundation modules, `io`, `engine` and `model`.
"""
