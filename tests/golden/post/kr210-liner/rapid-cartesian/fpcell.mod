MODULE fpcell
  ! fpcell 0.1.0 fp-post: rapid program, cartesian targets
  ! cell kr210-liner sha256:8f006b0965a6feee8df924d0fa2af1e4d2e786707dd8c3934b634bfc9e9cc69e
  ! trajectory sha256:84ab8d82cd0c6613cf6b4dea90a378658b346e4e67d3ca00a290a4cf780a0d9e
  ! config sha256:3578534ae844214361f5750872d24ae872782681f313a9bfb85d0d3ca01ebcbd
  ! courses (2): synthetic/000 synthetic/001
  PERS tooldata tHead:=[TRUE,[[0.000,0.000,400.000],[1.0000000,0.0000000,0.0000000,0.0000000]],[50.000,[0.000,0.000,200.000],[1,0,0,0],0,0,0]];
  TASK PERS wobjdata wPart:=[FALSE,FALSE,"STN1",[[0,0,0],[1,0,0,0]],[[1200.000,0.000,0.000],[1.0000000,0.0000000,0.0000000,0.0000000]]];
  PROC main()
    ConfJ\On;
    ConfL\On;
    ActUnit STN1;
    fpcell_01_run;
    DeactUnit STN1;
  ENDPROC
ENDMODULE
