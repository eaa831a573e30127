# examples are built so that they keep compiling; run them by hand (see each README)
