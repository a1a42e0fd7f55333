% The block world under uncertainty: perception is unsure of the blocks' materials (annotated
% disjunctions) and of whether it saw a block at all (probabilistic facts). The rules are the
% crisp tower rules; ProbLog semantics gives the probability that a list of blocks is a tower.
% Used by `tools/run demo` (strata prob and strata mpe).

0.95::block(b1). 0.90::block(b2). 0.97::block(b3). 0.60::block(b4).
0.85::material(b1, stone); 0.10::material(b1, brick) :- block(b1).
0.70::material(b2, brick); 0.25::material(b2, glass) :- block(b2).
0.80::material(b3, glass); 0.15::material(b3, wood)  :- block(b3).
0.50::material(b4, stone); 0.40::material(b4, brick) :- block(b4).

level(stone, z1). level(brick, z2). level(glass, z3). level(wood, z4).
succ_z(z1, z2). succ_z(z2, z3). succ_z(z3, z4).
target_z(B, Z) :- material(B, M), level(M, Z).

tower_from([B], Z) :- target_z(B, Z).
tower_from([B|Rest], Z) :- Rest = [_|_], target_z(B, Z), succ_z(Z, Z1), tower_from(Rest, Z1).

query(tower_from([b1, b2, b3], z1)).
query(tower_from([b4, b2, b3], z1)).
query(target_z(b2, Z)).
evidence(block(b4)).
