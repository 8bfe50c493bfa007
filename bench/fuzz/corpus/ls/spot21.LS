/PROG  SPOT21_R1
/ATTR
OWNER		= MNEDITOR;
COMMENT		= "spot21";
PROG_SIZE	= 0;
CREATE		= DATE 00-01-01  TIME 00:00:00;
MODIFIED	= DATE 00-01-01  TIME 00:00:00;
FILE_NAME	= SPOT21_R;
VERSION		= 0;
LINE_COUNT	= 30;
MEMORY_SIZE	= 0;
PROTECT		= READ_WRITE;
TCD:  STACK_SIZE	= 0,
      TASK_PRIORITY	= 50,
      TIME_SLICE	= 0,
      BUSY_LAMP_OFF	= 0,
      ABORT_REQUEST	= 0,
      PAUSE_REQUEST	= 0;
DEFAULT_GROUP	= 1,*,*,*,*;
CONTROL_CODE	= 00000000 00000000;
/APPL
  SPOT : TRUE ;
  SPOT Welding Equipment Number : 1 ;
/MN
   1:  !spot21 R1 ;
   2:  UFRAME_NUM=0 ;
   3:  UTOOL_NUM=1 ;
   4:J P[1] 30% FINE    ;
   5:J P[2] 30% CNT50    ;
   6:J P[3] 30% FINE    ;
   7:L P[4] 80mm/sec FINE
    :  SPOT[SD=1,P=1,S=1,ED=1]    ;
   8:J P[5] 30% FINE
    :  SPOT[SD=1,P=1,S=1,ED=1]    ;
   9:J P[6] 30% FINE
    :  SPOT[SD=1,P=1,S=1,ED=1]    ;
  10:J P[7] 30% FINE
    :  SPOT[SD=1,P=1,S=1,ED=1]    ;
  11:J P[8] 30% FINE
    :  SPOT[SD=1,P=1,S=1,ED=1]    ;
  12:J P[9] 30% FINE
    :  SPOT[SD=1,P=1,S=1,ED=1]    ;
  13:J P[10] 30% FINE
    :  SPOT[SD=1,P=1,S=1,ED=1]    ;
  14:J P[11] 30% FINE
    :  SPOT[SD=1,P=1,S=1,ED=1]    ;
  15:J P[12] 30% FINE
    :  SPOT[SD=1,P=1,S=1,ED=1]    ;
  16:J P[13] 30% FINE
    :  SPOT[SD=1,P=1,S=1,ED=1]    ;
  17:J P[14] 30% FINE
    :  SPOT[SD=1,P=1,S=1,ED=1]    ;
  18:J P[15] 30% FINE
    :  SPOT[SD=1,P=1,S=1,ED=1]    ;
  19:J P[16] 30% FINE
    :  SPOT[SD=1,P=1,S=1,ED=1]    ;
  20:J P[17] 30% FINE
    :  SPOT[SD=1,P=1,S=1,ED=1]    ;
  21:J P[18] 30% FINE
    :  SPOT[SD=1,P=1,S=1,ED=1]    ;
  22:J P[19] 30% FINE
    :  SPOT[SD=1,P=1,S=1,ED=1]    ;
  23:J P[20] 30% FINE
    :  SPOT[SD=1,P=1,S=1,ED=1]    ;
  24:J P[21] 30% FINE
    :  SPOT[SD=1,P=1,S=1,ED=1]    ;
  25:J P[22] 30% FINE
    :  SPOT[SD=1,P=1,S=1,ED=1]    ;
  26:J P[23] 30% FINE
    :  SPOT[SD=1,P=1,S=1,ED=1]    ;
  27:J P[24] 30% FINE
    :  SPOT[SD=1,P=1,S=1,ED=1]    ;
  28:L P[25] 80mm/sec FINE    ;
  29:J P[26] 30% CNT50    ;
  30:J P[1] 30% FINE    ;
/POS
P[1]{
   GP1:
	UF : 0, UT : 1,	
	J1=     0.000 deg,	J2=     0.000 deg,	J3=     0.000 deg,
	J4=     0.000 deg,	J5=   -90.000 deg,	J6=     0.000 deg
};
P[2]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'F U T, 0, 0, 0',
	X =  1358.900  mm,	Y =  -235.000  mm,	Z =   294.000  mm,
	W =  -175.900 deg,	P =   -71.500 deg,	R =    -4.400 deg
};
P[3]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'F U T, 0, 0, 0',
	X =  1358.900  mm,	Y =  -235.000  mm,	Z =   194.000  mm,
	W =  -175.900 deg,	P =   -71.500 deg,	R =    -4.400 deg
};
P[4]{
   GP1:
	UF : 0, UT : 1,	
	J1=   -14.642 deg,	J2=    23.602 deg,	J3=   -42.196 deg,
	J4=    19.129 deg,	J5=    47.482 deg,	J6=   -15.375 deg
};
P[5]{
   GP1:
	UF : 0, UT : 1,	
	J1=   -14.980 deg,	J2=    20.143 deg,	J3=   -42.749 deg,
	J4=    19.406 deg,	J5=    48.088 deg,	J6=   -15.446 deg
};
P[6]{
   GP1:
	UF : 0, UT : 1,	
	J1=   -15.773 deg,	J2=    12.887 deg,	J3=   -42.689 deg,
	J4=    20.365 deg,	J5=    48.186 deg,	J6=   -16.120 deg
};
P[7]{
   GP1:
	UF : 0, UT : 1,	
	J1=   -14.106 deg,	J2=    16.280 deg,	J3=   -43.153 deg,
	J4=    18.152 deg,	J5=    48.265 deg,	J6=   -14.458 deg
};
P[8]{
   GP1:
	UF : 0, UT : 1,	
	J1=   -12.978 deg,	J2=    14.405 deg,	J3=   -43.052 deg,
	J4=    16.613 deg,	J5=    47.880 deg,	J6=   -13.353 deg
};
P[9]{
   GP1:
	UF : 0, UT : 1,	
	J1=   -11.768 deg,	J2=    12.121 deg,	J3=   -42.830 deg,
	J4=    15.067 deg,	J5=    47.425 deg,	J6=   -12.282 deg
};
P[10]{
   GP1:
	UF : 0, UT : 1,	
	J1=   -11.554 deg,	J2=    15.842 deg,	J3=   -43.364 deg,
	J4=    14.750 deg,	J5=    47.941 deg,	J6=   -11.984 deg
};
P[11]{
   GP1:
	UF : 0, UT : 1,	
	J1=   -10.361 deg,	J2=    14.009 deg,	J3=   -43.123 deg,
	J4=    13.125 deg,	J5=    47.459 deg,	J6=   -10.829 deg
};
P[12]{
   GP1:
	UF : 0, UT : 1,	
	J1=   -10.080 deg,	J2=    19.428 deg,	J3=   -43.180 deg,
	J4=    12.832 deg,	J5=    47.506 deg,	J6=   -10.634 deg
};
P[13]{
   GP1:
	UF : 0, UT : 1,	
	J1=   -11.323 deg,	J2=    19.454 deg,	J3=   -43.077 deg,
	J4=    14.510 deg,	J5=    47.621 deg,	J6=   -11.862 deg
};
P[14]{
   GP1:
	UF : 0, UT : 1,	
	J1=   -10.880 deg,	J2=    26.428 deg,	J3=   -41.725 deg,
	J4=    14.229 deg,	J5=    46.228 deg,	J6=   -11.888 deg
};
P[15]{
   GP1:
	UF : 0, UT : 1,	
	J1=    -9.740 deg,	J2=    26.315 deg,	J3=   -41.832 deg,
	J4=    12.653 deg,	J5=    46.134 deg,	J6=   -10.708 deg
};
P[16]{
   GP1:
	UF : 0, UT : 1,	
	J1=    -7.487 deg,	J2=    27.941 deg,	J3=   -41.213 deg,
	J4=     9.659 deg,	J5=    45.200 deg,	J6=    -8.562 deg
};
P[17]{
   GP1:
	UF : 0, UT : 1,	
	J1=    -7.533 deg,	J2=    22.733 deg,	J3=   -42.639 deg,
	J4=     9.492 deg,	J5=    46.613 deg,	J6=    -8.278 deg
};
P[18]{
   GP1:
	UF : 0, UT : 1,	
	J1=    -8.839 deg,	J2=    19.240 deg,	J3=   -43.257 deg,
	J4=    11.155 deg,	J5=    47.393 deg,	J6=    -9.411 deg
};
P[19]{
   GP1:
	UF : 0, UT : 1,	
	J1=    -8.918 deg,	J2=    17.443 deg,	J3=   -43.216 deg,
	J4=    11.268 deg,	J5=    47.364 deg,	J6=    -9.499 deg
};
P[20]{
   GP1:
	UF : 0, UT : 1,	
	J1=    -7.683 deg,	J2=    15.588 deg,	J3=   -43.450 deg,
	J4=     9.570 deg,	J5=    47.432 deg,	J6=    -8.242 deg
};
P[21]{
   GP1:
	UF : 0, UT : 1,	
	J1=    -7.749 deg,	J2=    11.918 deg,	J3=   -42.942 deg,
	J4=     9.641 deg,	J5=    46.905 deg,	J6=    -8.326 deg
};
P[22]{
   GP1:
	UF : 0, UT : 1,	
	J1=    -2.403 deg,	J2=    13.906 deg,	J3=   -43.451 deg,
	J4=     2.310 deg,	J5=    47.005 deg,	J6=    -2.950 deg
};
P[23]{
   GP1:
	UF : 0, UT : 1,	
	J1=    -2.607 deg,	J2=    19.248 deg,	J3=   -43.284 deg,
	J4=     2.695 deg,	J5=    46.869 deg,	J6=    -3.262 deg
};
P[24]{
   GP1:
	UF : 0, UT : 1,	
	J1=    -2.862 deg,	J2=    26.253 deg,	J3=   -41.857 deg,
	J4=     3.118 deg,	J5=    45.455 deg,	J6=    -3.622 deg
};
P[25]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'F U T, 0, 0, 0',
	X =  1414.600  mm,	Y =   -51.200  mm,	Z =   185.400  mm,
	W =  -175.900 deg,	P =   -71.500 deg,	R =    -4.400 deg
};
P[26]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'F U T, 0, 0, 0',
	X =  1414.600  mm,	Y =   -51.200  mm,	Z =   285.400  mm,
	W =  -175.900 deg,	P =   -71.500 deg,	R =    -4.400 deg
};
/END
