description: "The paper's experiments, Ex. 1-6, every run of each (kinematic + oracle, as the paper)"
seeds: 1
blocks:
  - {name: ex1, base: paper/ex1_stationary, factors: {run: experiment}}
  - {name: ex2, base: paper/ex2_stationary_c, factors: {run: experiment}}
  - {name: ex3, base: paper/ex3_obstacle_los, factors: {run: experiment}}
  - {name: ex4, base: paper/ex4_line, factors: {run: experiment}}
  - {name: ex5, base: paper/ex5_circle, factors: {run: experiment}}
  - {name: ex6, base: paper/ex6_obstacle_moving, factors: {run: experiment}}
