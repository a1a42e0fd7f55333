% A small block-assembly world, in the spirit of the paper's: blocks with materials,
% a 3x3 grid of sites, and the rules of a tower (stone, brick, glass, wood from the bottom up).
% Used by `tools/run demo` to show the engine.

block(b1). block(b2). block(b3). block(b4). block(b5).
material(b1, stone). material(b2, brick). material(b3, glass).
material(b4, wood).  material(b5, stone).
colour(b1, red). colour(b2, blue). colour(b3, white). colour(b4, green). colour(b5, red).

stone(stone). brick(brick). glass(glass). wood(wood).
z1(z1). z2(z2). z3(z3). z4(z4).
succ_z(z1, z2). succ_z(z2, z3). succ_z(z3, z4).

target_z(B, Z) :- material(B, M), stone(M), z1(Z).
target_z(B, Z) :- material(B, M), brick(M), z2(Z).
target_z(B, Z) :- material(B, M), glass(M), z3(Z).
target_z(B, Z) :- material(B, M), wood(M), z4(Z).

head([H|_], H).
tail([_|T], T).
empty([]).

% A list of blocks is a tower from level Z when each block belongs at its level.
tower_from(L, Z) :- head(L, B), target_z(B, Z), tail(L, R), empty(R).
tower_from(L, Z) :- head(L, B), target_z(B, Z), tail(L, R), succ_z(Z, Z1), tower_from(R, Z1).

site(S) :- member(S, [s11,s12,s13,s21,s22,s23,s31,s32,s33]).
adj_h(s21, s22). adj_h(s22, s21). adj_h(s22, s23). adj_h(s23, s22).
adj_v(s12, s22). adj_v(s22, s12). adj_v(s22, s32). adj_v(s32, s22).
goal_anchor(s22).
blocked(s12).
free(S) :- site(S), \+ blocked(S).

% Towers of the given height from distinct blocks.
tower_of_height(N, T) :- length(T, N), tower_from(T, z1), all_distinct_blocks(T).
all_distinct_blocks(T) :- sort(T, S), length(T, N), length(S, N).

% Sites next to the anchor where a second tower may stand.
second_site(S) :- goal_anchor(A), ( adj_h(A, S) ; adj_v(A, S) ), free(S).
