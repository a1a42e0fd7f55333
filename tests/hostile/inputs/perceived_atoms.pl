% /tmp/r/workspace_2.png
0.999095::block(b0).
0.999105::block(b4).
0.999139::block(b7).
0.999058::block(b8).
0.999094::block(b16).
0.999317::block(b20).
0.00839187::block(b23).
0.999358::block(b24).
0.99883::block(b26).
0.998971::block(b31).
0.998831::block(b35).
0.00346263::block(b38).
0.999401::block(b42).
0.999145::block(b49).
0.00839187::at(b23,s13,z2).
0.005::blocked(s11).
0.995::blocked(s12).
0.005::blocked(s13).
0.005::blocked(s21).
0.005::blocked(s22).
0.005::blocked(s23).
0.005::blocked(s31).
0.995::blocked(s32).
0.005::blocked(s33).
0.9996::color(b0,red) :- block(b0).
0.998238::material(b0,stone) :- block(b0).
0.984652::shape(b0,cube); 0.0102323::shape(b0,cylinder); 0.00511558::shape(b0,prism) :- block(b0).
0.9996::color(b4,green) :- block(b4).
0.998572::material(b4,stone) :- block(b4).
0.0160347::shape(b4,cube); 0.983593::shape(b4,cylinder) :- block(b4).
0.9996::color(b7,blue) :- block(b7).
0.99584::shape(b7,cylinder) :- block(b7).
0.9996::color(b8,blue) :- block(b8).
0.999509::material(b8,stone) :- block(b8).
0.999264::shape(b8,prism) :- block(b8).
0.9996::color(b16,red) :- block(b16).
0.998755::material(b16,brick) :- block(b16).
0.0112885::shape(b16,cube); 0.987709::shape(b16,cylinder) :- block(b16).
0.9996::color(b20,green) :- block(b20).
0.997328::material(b20,brick) :- block(b20).
0.996889::shape(b20,prism) :- block(b20).
0.0641745::color(b23,red); 0.026885::color(b23,blue); 0.872883::color(b23,yellow); 0.0352296::color(b23,white) :- block(b23).
0.9996::material(b23,brick) :- block(b23).
0.97988::shape(b23,cube); 0.0183105::shape(b23,cylinder) :- block(b23).
0.9996::color(b24,yellow) :- block(b24).
0.998464::material(b24,brick) :- block(b24).
0.981952::shape(b24,cube); 0.0117699::shape(b24,cylinder); 0.00627849::shape(b24,prism) :- block(b24).
0.9996::color(b26,yellow) :- block(b26).
0.997318::shape(b26,prism) :- block(b26).
0.999127::color(b31,red) :- block(b31).
0.998858::material(b31,glass) :- block(b31).
0.0786883::shape(b31,cube); 0.867808::shape(b31,cylinder); 0.0535041::shape(b31,prism) :- block(b31).
0.998449::color(b35,green) :- block(b35).
0.999444::material(b35,glass) :- block(b35).
0.997668::shape(b35,prism) :- block(b35).
0.147199::color(b38,red); 0.0777339::color(b38,blue); 0.745581::color(b38,yellow); 0.0261928::color(b38,white) :- block(b38).
0.9996::material(b38,brick) :- block(b38).
0.977133::shape(b38,cube); 0.0220511::shape(b38,cylinder) :- block(b38).
0.9996::color(b42,white) :- block(b42).
0.986393::shape(b42,cube); 0.00706986::shape(b42,cylinder); 0.00653669::shape(b42,prism) :- block(b42).
0.9996::color(b49,green) :- block(b49).
0.999582::material(b49,wood) :- block(b49).
0.0130583::shape(b49,cube); 0.986587::shape(b49,cylinder) :- block(b49).
