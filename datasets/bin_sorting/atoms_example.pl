% datasets/bin_sorting/atoms_example.pl — weighted atoms of one uncertain bin-sorting scene, in
% ProbLog syntax (as `strata perceive --emit problog` writes them for the block world): eight
% items whose presence and category are uncertain, and bins that may be out of service.
%   strata plan --task datasets/bin_sorting --rules datasets/bin_sorting/h_gt.pl \
%               --atoms datasets/bin_sorting/atoms_example.pl
0.95::item(o0). 0.9::item(o3). 0.93::item(o9). 0.97::item(o6). 0.9::item(o13). 0.92::item(o16). 0.9::item(o25). 0.9::item(o27).
size(o0,small). size(o3,large). size(o6,medium). size(o9,small).   % sizes as seen (read as certain here)
size(o13,medium). size(o16,small). size(o25,medium). size(o27,large).
0.9::category(o0,fruit); 0.1::category(o0,toy).
0.8::category(o3,fruit); 0.2::category(o3,tool).
0.9::category(o6,fruit).
0.85::category(o9,fruit); 0.1::category(o9,toy).
0.85::category(o13,tool). 0.9::category(o16,tool).
0.7::category(o25,toy); 0.3::category(o25,tool).
0.95::category(o27,toy).
0.9::blocked(c11). 0.2::blocked(c21). 0.9::blocked(c12). 0.1::blocked(c22). 0.5::blocked(c13). 0.5::blocked(c23).
