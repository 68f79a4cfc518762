MODULE fpcell
  ! fpcell 0.1.0 fp-post: rapid program, joint targets
  ! cell irb6700-mold sha256:81c2638ae89caaabe7138e69cf66e3f70a51ef51a3ce204ac3e8eee982ed2434
  ! trajectory sha256:9b7cefb22610652f4f7d034da820267d38992852304c5ac53afc2c4a78c0656c
  ! config sha256:c97ffa3cb85654a3552fa575eb223fcc450b121264c0ed5747d665a81fbedcec
  ! courses (2): synthetic/000 synthetic/001
  PERS tooldata tHead:=[TRUE,[[0.000,0.000,400.000],[1.0000000,0.0000000,0.0000000,0.0000000]],[50.000,[0.000,0.000,200.000],[1,0,0,0],0,0,0]];
  PROC main()
    ConfJ\On;
    ConfL\On;
    ActUnit STN1;
    fpcell_01_run;
    DeactUnit STN1;
  ENDPROC
ENDMODULE
