/PROG  FR65_74SL_R1
/ATTR
OWNER		= MNEDITOR;
COMMENT		= "FR65-74sl";
PROG_SIZE	= 0;
CREATE		= DATE 00-01-01  TIME 00:00:00;
MODIFIED	= DATE 00-01-01  TIME 00:00:00;
FILE_NAME	= FR65_74S;
VERSION		= 0;
LINE_COUNT	= 24;
MEMORY_SIZE	= 0;
PROTECT		= READ_WRITE;
TCD:  STACK_SIZE	= 0,
      TASK_PRIORITY	= 50,
      TIME_SLICE	= 0,
      BUSY_LAMP_OFF	= 0,
      ABORT_REQUEST	= 0,
      PAUSE_REQUEST	= 0;
DEFAULT_GROUP	= 1,1,*,*,*;
CONTROL_CODE	= 00000000 00000000;
/APPL
  ARC Welding Equipment : 1,*,*,*,*;
/MN
   1:  !FR65-74sl R1 ;
   2:  UFRAME_NUM=0 ;
   3:  UTOOL_NUM=1 ;
   4:J P[1] 30% FINE    ;
   5:J P[2] 30% CNT50    ;
   6:J P[3] 30% FINE    ;
   7:  Search Start[1] PR[10] ;
   8:L P[4] 80mm/sec FINE Search[+X]    ;
   9:L P[4] 35mm/sec FINE Search[+Z]    ;
  10:  Search End ;
  11:  Touch Offset PR[10] ;
  12:L P[5] 80mm/sec FINE
    :  Arc Start[1]    ;
  13:L P[6] WELD_SPEED FINE
    :  Arc End[1]    ;
  14:  Touch Offset End ;
  15:L P[7] 80mm/sec FINE    ;
  16:J P[8] 30% CNT50    ;
  17:J P[9] 30% CNT50    ;
  18:J P[10] 30% FINE    ;
  19:  Search Start[1] PR[10] ;
  20:L P[11] 80mm/sec FINE Search[+X]    ;
  21:L P[11] 35mm/sec FINE Search[+Z]    ;
  22:  Search End ;
  23:  Touch Offset PR[10] ;
  24:L P[12] 80mm/sec FINE
    :  Arc Start[1]    ;
/POS
P[1]{
   GP1:
	UF : 0, UT : 1,	
	J1=     0.000 deg,	J2=     0.000 deg,	J3=     0.000 deg,
	J4=     0.000 deg,	J5=    90.000 deg,	J6=     0.000 deg
   GP2:
	UF : 0, UT : 1,	
	J1=     0.000  mm,	J2=     0.000  mm,	J3=  2500.000  mm,
	J4=     0.000 deg
};
P[2]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'F U T, 0, 0, 0',
	X =   830.400  mm,	Y =   296.900  mm,	Z =   780.400  mm,
	W =     0.000 deg,	P =   -45.900 deg,	R =   166.000 deg
   GP2:
	UF : 0, UT : 1,	
	J1=  2494.000  mm,	J2= -1070.500  mm,	J3=  2130.400  mm,
	J4=     0.000 deg
};
P[3]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'F U T, 0, 0, 0',
	X =   830.400  mm,	Y =   296.900  mm,	Z =   780.400  mm,
	W =     0.000 deg,	P =   -45.900 deg,	R =   166.000 deg
   GP2:
	UF : 0, UT : 1,	
	J1=  2494.000  mm,	J2= -1070.500  mm,	J3=  1300.000  mm,
	J4=     0.000 deg
};
P[4]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'F U T, 0, 0, 0',
	X =   870.000  mm,	Y =   239.500  mm,	Z =   820.000  mm,
	W =     0.000 deg,	P =   -45.900 deg,	R =   166.000 deg
   GP2:
	UF : 0, UT : 1,	
	J1=  2494.000  mm,	J2= -1070.500  mm,	J3=  1300.000  mm,
	J4=     0.000 deg
};
P[5]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'F U T, 0, 0, 0',
	X =   900.000  mm,	Y =   279.500  mm,	Z =   850.000  mm,
	W =     0.000 deg,	P =   -45.900 deg,	R =   166.000 deg
   GP2:
	UF : 0, UT : 1,	
	J1=  2494.000  mm,	J2= -1070.500  mm,	J3=  1300.000  mm,
	J4=     0.000 deg
};
P[6]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'F U T, 0, 0, 0',
	X =   900.000  mm,	Y =  -279.500  mm,	Z =   850.000  mm,
	W =     0.000 deg,	P =   -50.100 deg,	R =   146.600 deg
   GP2:
	UF : 0, UT : 1,	
	J1=  2494.000  mm,	J2= -1070.500  mm,	J3=  1300.000  mm,
	J4=     0.000 deg
};
P[7]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'F U T, 0, 0, 0',
	X =   835.900  mm,	Y =  -237.200  mm,	Z =   785.900  mm,
	W =     0.000 deg,	P =   -50.100 deg,	R =   146.600 deg
   GP2:
	UF : 0, UT : 1,	
	J1=  2494.000  mm,	J2= -1070.500  mm,	J3=  1300.000  mm,
	J4=     0.000 deg
};
P[8]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'F U T, 0, 0, 0',
	X =   835.900  mm,	Y =  -237.200  mm,	Z =   785.900  mm,
	W =     0.000 deg,	P =   -50.100 deg,	R =   146.600 deg
   GP2:
	UF : 0, UT : 1,	
	J1=  2494.000  mm,	J2= -1070.500  mm,	J3=  2135.900  mm,
	J4=     0.000 deg
};
P[9]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'F U T, 0, 0, 0',
	X =   835.900  mm,	Y =   751.200  mm,	Z =   785.900  mm,
	W =     0.000 deg,	P =   -50.100 deg,	R =  -146.600 deg
   GP2:
	UF : 0, UT : 1,	
	J1=  2600.500  mm,	J2= -1656.000  mm,	J3=  2135.900  mm,
	J4=    90.000 deg
};
P[10]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'F U T, 0, 0, 0',
	X =   835.900  mm,	Y =   751.200  mm,	Z =   785.900  mm,
	W =     0.000 deg,	P =   -50.100 deg,	R =  -146.600 deg
   GP2:
	UF : 0, UT : 1,	
	J1=  2600.500  mm,	J2= -1656.000  mm,	J3=  1300.000  mm,
	J4=    90.000 deg
};
P[11]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'F U T, 0, 0, 0',
	X =   870.000  mm,	Y =   753.500  mm,	Z =   820.000  mm,
	W =     0.000 deg,	P =   -50.100 deg,	R =  -146.600 deg
   GP2:
	UF : 0, UT : 1,	
	J1=  2600.500  mm,	J2= -1656.000  mm,	J3=  1300.000  mm,
	J4=    90.000 deg
};
P[12]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'F U T, 0, 0, 0',
	X =   900.000  mm,	Y =   793.500  mm,	Z =   850.000  mm,
	W =     0.000 deg,	P =   -50.100 deg,	R =  -146.600 deg
   GP2:
	UF : 0, UT : 1,	
	J1=  2600.500  mm,	J2= -1656.000  mm,	J3=  1300.000  mm,
	J4=    90.000 deg
};
/END
