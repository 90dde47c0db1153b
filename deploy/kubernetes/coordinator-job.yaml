# The coordinator: runs the job in the ConfigMap (job.textproto) once all worker replicas are
# live, writes the run to the results volume and ends. DDS: cluster.xml on the pod's eth0, no
# peers of its own (the workers announce themselves to it), DDS Security with the coordinator's
# identity from the Secret ramone-certs-coordinator (deploy/kubernetes/make-secret).
apiVersion: batch/v1
kind: Job
metadata:
  name: ramone-coordinator
  namespace: ramone-tune
  labels:
    app.kubernetes.io/name: ramone-tune
    app.kubernetes.io/component: coordinator
spec:
  # A failed pod is started again and resumes the run from its checkpoint (the entry point
  # passes --resume when the output directory holds one).
  backoffLimit: 3
  template:
    metadata:
      labels:
        app.kubernetes.io/name: ramone-tune
        app.kubernetes.io/component: coordinator
    spec:
      restartPolicy: Never
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
      containers:
        - name: coordinator
          image: ramone-tune:0.1.0
          imagePullPolicy: IfNotPresent
          args:
            - coordinator
            - --config
            - /etc/ramone-tune/config/job.textproto
            - --out
            - /results/run
            - --min-workers
            - "4"
            - --domain
            - "0"
          env:
            - name: CYCLONEDDS_URI
              value: file:///etc/ramone-tune/config/cluster.xml,file:///etc/ramone-tune/config/secure.xml
            - name: RAMONE_DDS_INTERFACE
              value: eth0
            - name: RAMONE_DDS_CERTS
              value: /etc/ramone-tune/certs
            - name: RAMONE_DDS_IDENTITY
              value: coordinator
          resources:
            requests:
              cpu: 500m
              memory: 256Mi
          volumeMounts:
            - name: config
              mountPath: /etc/ramone-tune/config
              readOnly: true
            - name: certs
              mountPath: /etc/ramone-tune/certs
              readOnly: true
            - name: results
              mountPath: /results
      volumes:
        - name: config
          configMap:
            name: ramone-config
        - name: certs
          secret:
            secretName: ramone-certs-coordinator
            defaultMode: 0440  # group: fsGroup below
        - name: results
          persistentVolumeClaim:
            claimName: ramone-results
