pos(above(b1,b2)). pos(above(b1,b3)). pos(above(b1,b4)). pos(above(b2,b4)).
pos(above(b3,b4)). pos(above(b5,b7)). pos(above(b6,b7)).
neg(above(b2,b1)). neg(above(b4,b1)). neg(above(b1,b1)). neg(above(b1,b5)).
neg(above(b5,b3)). neg(above(b7,b5)). neg(above(b4,b3)).
